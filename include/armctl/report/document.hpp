#pragma once

// A report written once and rendered twice: as Markdown (report.md, figures linked) and as one
// self-contained HTML page (report.html, figures inlined as data URIs: no network, no files).

#include <string>
#include <variant>
#include <vector>

namespace armctl::report {

class Document {
 public:
  explicit Document(std::string title) : title_(std::move(title)) {}

  void Section(std::string title);
  void Paragraph(std::string text);
  void Table(std::vector<std::string> header, std::vector<std::vector<std::string>> rows);
  void List(std::vector<std::string> items);
  /// A figure: `png` is the image's bytes (inlined in HTML), `path` where Markdown links it.
  void Figure(std::string path, std::string caption, std::string png);

  std::string Markdown() const;
  std::string Html() const;

 private:
  struct SectionBlock {
    std::string title;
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
  struct FigureBlock {
    std::string path, caption, png;
  };
  using Block = std::variant<SectionBlock, ParagraphBlock, TableBlock, ListBlock, FigureBlock>;

  std::string title_;
  std::vector<Block> blocks_;
};

/// Text with &, < and > escaped for HTML (also inside attributes quoted with ").
std::string HtmlEscape(const std::string& text);

/// RFC 4648 base64 of bytes.
std::string Base64(const std::string& bytes);

}  // namespace armctl::report
