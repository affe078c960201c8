#pragma once

// A report written once and rendered twice: as Markdown (report.md, figures linked) and as one
// self-contained HTML page (report.html: figures inlined as data URIs, scripts inline; no
// network, no files). The page has a contents list, collapsible sections (open by default),
// figures grouped with their panels and sortable tables; without JavaScript every figure and
// table is still there, only sorting and the embedded interactive parts are lost.

#include <set>
#include <string>
#include <variant>
#include <vector>

namespace armctl::report {

class Document {
 public:
  explicit Document(std::string title) : title_(std::move(title)) {}

  /// A section; `id` is its anchor (an identifier: letters, digits, '-', '_'), or empty for
  /// one made from the title. Two sections never share an anchor (a repeat gets "-2", ...).
  void Section(std::string title, std::string id = "");
  void Paragraph(std::string text);
  void Table(std::vector<std::string> header, std::vector<std::vector<std::string>> rows);
  void List(std::vector<std::string> items);
  /// A figure: `png` is the image's bytes (inlined in HTML), `path` where Markdown links it.
  struct FigureRef {
    std::string path, caption, png;
  };
  void Figure(std::string path, std::string caption, std::string png);
  /// Figures shown together under one title (a thesis figure's panels with their torques and
  /// estimation errors).
  void FigureGroup(std::string title, std::vector<FigureRef> figures);
  /// An interactive part: `html` is inserted into the page as is (the caller escapes what it
  /// holds and closes every element), `markdown` stands for it in report.md.
  void Embed(std::string html, std::string markdown);

  std::string Markdown() const;
  std::string Html() const;

 private:
  struct SectionBlock {
    std::string title, id;
  };
  struct ParagraphBlock {
    std::string text;
  };
  struct TableBlock {
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
  };
  struct ListBlock {
    std::vector<std::string> items;
  };
  struct GroupBlock {
    std::string title;
    std::vector<FigureRef> figures;
  };
  struct EmbedBlock {
    std::string html, markdown;
  };
  using Block = std::variant<SectionBlock, ParagraphBlock, TableBlock, ListBlock, FigureRef,
                             GroupBlock, EmbedBlock>;

  std::string title_;
  std::vector<Block> blocks_;
  std::set<std::string> anchors_;
};

/// An anchor made from a title: lower-case letters and digits, other runs of characters '-'.
std::string AnchorOf(const std::string& title);

/// Text with &, < and > escaped for HTML (also inside attributes quoted with ").
std::string HtmlEscape(const std::string& text);

/// RFC 4648 base64 of bytes.
std::string Base64(const std::string& bytes);

}  // namespace armctl::report
