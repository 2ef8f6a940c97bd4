#include "analysis/report_document.hpp"

#include "core/file_io.hpp"

#include <fmt/format.h>

namespace apparatus::analysis {

void ReportDocument::heading(std::string text, int level) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::Heading;
  b.level = level;
  b.text = std::move(text);
  blocks.push_back(std::move(b));
}

void ReportDocument::paragraph(std::string text) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::Paragraph;
  b.text = std::move(text);
  blocks.push_back(std::move(b));
}

void ReportDocument::list(std::vector<std::string> items) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::List;
  b.items = std::move(items);
  blocks.push_back(std::move(b));
}

void ReportDocument::table(std::vector<std::string> header,
                           std::vector<std::vector<std::string>> rows) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::Table;
  b.header = std::move(header);
  b.rows = std::move(rows);
  blocks.push_back(std::move(b));
}

void ReportDocument::figure(std::filesystem::path image, std::string caption) {
  ReportBlock b;
  b.kind = ReportBlock::Kind::Figure;
  b.image = std::move(image);
  b.text = std::move(caption);
  blocks.push_back(std::move(b));
}

std::string base64Encode(std::string_view bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    unsigned v = (unsigned char)bytes[i] << 16 | (unsigned char)bytes[i + 1] << 8 |
                 (unsigned char)bytes[i + 2];
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += kAlphabet[v >> 6 & 63];
    out += kAlphabet[v & 63];
  }
  if (i < bytes.size()) {
    unsigned v = (unsigned char)bytes[i] << 16;
    if (i + 1 < bytes.size()) v |= (unsigned char)bytes[i + 1] << 8;
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += i + 1 < bytes.size() ? kAlphabet[v >> 6 & 63] : '=';
    out += '=';
  }
  return out;
}

std::string htmlEscape(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

namespace {

std::string markdownCell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += "\\|";
    else if (c == '\n') out += ' ';
    else out += c;
  }
  return out;
}

// The caption's first sentence, as the figure's alternative text.
std::string altText(const std::string& caption) {
  auto end = caption.find(". ");
  return end == std::string::npos ? caption : caption.substr(0, end);
}

}  // namespace

std::string renderMarkdown(const ReportDocument& doc) {
  std::string out = "# " + doc.title + "\n\n";
  for (const auto& b : doc.blocks) {
    switch (b.kind) {
      case ReportBlock::Kind::Heading:
        out += std::string(std::size_t(b.level), '#') + " " + b.text + "\n\n";
        break;
      case ReportBlock::Kind::Paragraph: out += b.text + "\n\n"; break;
      case ReportBlock::Kind::List:
        for (const auto& item : b.items) out += "- " + item + "\n";
        out += "\n";
        break;
      case ReportBlock::Kind::Table: {
        out += "|";
        for (const auto& h : b.header) out += " " + markdownCell(h) + " |";
        out += "\n|";
        for (std::size_t i = 0; i < b.header.size(); ++i) out += i == 0 ? " --- |" : " ---: |";
        out += "\n";
        for (const auto& row : b.rows) {
          out += "|";
          for (const auto& cell : row) out += " " + markdownCell(cell) + " |";
          out += "\n";
        }
        out += "\n";
        break;
      }
      case ReportBlock::Kind::Figure:
        out += fmt::format("![{}]({})\n\n*{}*\n\n", markdownCell(altText(b.text)),
                           b.image.generic_string(), b.text);
        break;
    }
  }
  return out;
}

std::string renderHtml(const ReportDocument& doc, const std::filesystem::path& folder) {
  std::string out = R"(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>)" + htmlEscape(doc.title) + R"(</title>
<style>
body { font-family: "DejaVu Sans", "Helvetica Neue", Arial, sans-serif; color: #111; max-width: 1200px;
       margin: 2em auto; padding: 0 1.5em; line-height: 1.45; }
h1 { font-size: 1.7em; border-bottom: 2px solid #ddd; padding-bottom: .3em; }
h2 { font-size: 1.35em; margin-top: 2em; border-bottom: 1px solid #eee; }
h3 { font-size: 1.1em; }
table { border-collapse: collapse; margin: 1em 0; font-size: .9em; }
th, td { border: 1px solid #ccc; padding: .25em .6em; text-align: right; }
th:first-child, td:first-child { text-align: left; }
th { background: #f3f3f3; }
figure { margin: 1.5em 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #eee; }
figcaption { font-size: .9em; color: #333; margin-top: .4em; }
.missing { color: #a00; }
</style>
</head>
<body>
<h1>)" + htmlEscape(doc.title) + "</h1>\n";
  for (const auto& b : doc.blocks) {
    switch (b.kind) {
      case ReportBlock::Kind::Heading:
        out += fmt::format("<h{0}>{1}</h{0}>\n", b.level, htmlEscape(b.text));
        break;
      case ReportBlock::Kind::Paragraph: out += "<p>" + htmlEscape(b.text) + "</p>\n"; break;
      case ReportBlock::Kind::List:
        out += "<ul>\n";
        for (const auto& item : b.items) out += "<li>" + htmlEscape(item) + "</li>\n";
        out += "</ul>\n";
        break;
      case ReportBlock::Kind::Table:
        out += "<table>\n<thead><tr>";
        for (const auto& h : b.header) out += "<th>" + htmlEscape(h) + "</th>";
        out += "</tr></thead>\n<tbody>\n";
        for (const auto& row : b.rows) {
          out += "<tr>";
          for (const auto& cell : row) out += "<td>" + htmlEscape(cell) + "</td>";
          out += "</tr>\n";
        }
        out += "</tbody>\n</table>\n";
        break;
      case ReportBlock::Kind::Figure: {
        std::string img;
        try {
          img = core::readFile(folder / b.image, std::size_t(64) << 20);
        } catch (const std::exception&) {
          out += "<p class=\"missing\">figure " + htmlEscape(b.image.generic_string()) +
                 " is missing</p>\n";
          break;
        }
        out += "<figure><img alt=\"" + htmlEscape(altText(b.text)) +
               "\" src=\"data:image/png;base64," + base64Encode(img) + "\"><figcaption>" +
               htmlEscape(b.text) + "</figcaption></figure>\n";
        break;
      }
    }
  }
  out += "</body>\n</html>\n";
  return out;
}

}  // namespace apparatus::analysis
