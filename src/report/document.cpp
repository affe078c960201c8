#include "armctl/report/document.hpp"

#include <fmt/format.h>

#include <type_traits>

namespace armctl::report {

void Document::Section(std::string title) { blocks_.emplace_back(SectionBlock{std::move(title)}); }
void Document::Paragraph(std::string text) {
  blocks_.emplace_back(ParagraphBlock{std::move(text)});
}
void Document::Table(std::vector<std::string> header, std::vector<std::vector<std::string>> rows) {
  blocks_.emplace_back(TableBlock{std::move(header), std::move(rows)});
}
void Document::List(std::vector<std::string> items) {
  blocks_.emplace_back(ListBlock{std::move(items)});
}
void Document::Figure(std::string path, std::string caption, std::string png) {
  blocks_.emplace_back(FigureBlock{std::move(path), std::move(caption), std::move(png)});
}

namespace {

// Table cells for Markdown: a '|' in a cell (as in "peak |u|") would end it, so it is escaped.
std::vector<std::string> CellsOf(const std::vector<std::string>& cells) {
  std::vector<std::string> out;
  for (const std::string& cell : cells) {
    std::string escaped;
    for (const char c : cell) {
      if (c == '|') escaped += '\\';
      escaped += c;
    }
    out.push_back(std::move(escaped));
  }
  return out;
}

}  // namespace

std::string Document::Markdown() const {
  std::string md = fmt::format("# {}\n\n", title_);
  for (const Block& block : blocks_) {
    std::visit(
        [&md](const auto& b) {
          using B = std::decay_t<decltype(b)>;
          if constexpr (std::is_same_v<B, SectionBlock>) {
            md += fmt::format("\n## {}\n\n", b.title);
          } else if constexpr (std::is_same_v<B, ParagraphBlock>) {
            md += b.text + "\n\n";
          } else if constexpr (std::is_same_v<B, TableBlock>) {
            md += fmt::format("| {} |\n|", fmt::join(CellsOf(b.header), " | "));
            for (size_t i = 0; i < b.header.size(); ++i) md += " --- |";
            md += "\n";
            for (const auto& row : b.rows) {
              md += fmt::format("| {} |\n", fmt::join(CellsOf(row), " | "));
            }
            md += "\n";
          } else if constexpr (std::is_same_v<B, ListBlock>) {
            for (const auto& item : b.items) md += fmt::format("- {}\n", item);
            md += "\n";
          } else {
            md += fmt::format("![{0}]({1})\n\n*{0}*\n\n", b.caption, b.path);
          }
        },
        block);
  }
  return md;
}

std::string Document::Html() const {
  std::string body;
  for (const Block& block : blocks_) {
    std::visit(
        [&body](const auto& b) {
          using B = std::decay_t<decltype(b)>;
          if constexpr (std::is_same_v<B, SectionBlock>) {
            body += fmt::format("<h2>{}</h2>\n", HtmlEscape(b.title));
          } else if constexpr (std::is_same_v<B, ParagraphBlock>) {
            body += fmt::format("<p>{}</p>\n", HtmlEscape(b.text));
          } else if constexpr (std::is_same_v<B, TableBlock>) {
            body += "<table><tr>";
            for (const auto& h : b.header) body += "<th>" + HtmlEscape(h) + "</th>";
            body += "</tr>\n";
            for (const auto& row : b.rows) {
              body += "<tr>";
              for (const auto& c : row) body += "<td>" + HtmlEscape(c) + "</td>";
              body += "</tr>\n";
            }
            body += "</table>\n";
          } else if constexpr (std::is_same_v<B, ListBlock>) {
            body += "<ul>\n";
            for (const auto& item : b.items) body += fmt::format("<li>{}</li>\n", HtmlEscape(item));
            body += "</ul>\n";
          } else {
            body += fmt::format(
                "<figure><img alt=\"{0}\" src=\"data:image/png;base64,{1}\"/>"
                "<figcaption>{0}</figcaption></figure>\n",
                HtmlEscape(b.caption), Base64(b.png));
          }
        },
        block);
  }
  return fmt::format(
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{0}</title><style>"
      "body{{font-family:sans-serif;max-width:1000px;margin:auto}}table{{border-collapse:"
      "collapse;font-size:85%}}td,th{{border:1px solid #ccc;padding:2px 6px}}img{{max-width:"
      "100%}}</style></head><body>\n<h1>{0}</h1>\n{1}</body></html>\n",
      HtmlEscape(title_), body);
}

std::string HtmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Base64(const std::string& bytes) {
  static constexpr char kTable[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const unsigned b0 = static_cast<unsigned char>(bytes[i]);
    const unsigned b1 = i + 1 < bytes.size() ? static_cast<unsigned char>(bytes[i + 1]) : 0;
    const unsigned b2 = i + 2 < bytes.size() ? static_cast<unsigned char>(bytes[i + 2]) : 0;
    out += kTable[b0 >> 2];
    out += kTable[((b0 & 3) << 4) | (b1 >> 4)];
    out += i + 1 < bytes.size() ? kTable[((b1 & 15) << 2) | (b2 >> 6)] : '=';
    out += i + 2 < bytes.size() ? kTable[b2 & 63] : '=';
  }
  return out;
}

}  // namespace armctl::report
