#include "reports/html_page.h"

#include <cmark-gfm-core-extensions.h>
#include <cmark-gfm.h>

#include <cstdlib>
#include <fstream>
#include <memory>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace flowarrest::reports {

namespace {

namespace fs = std::filesystem;

constexpr const char* kStyle =
    "body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;line-height:1.4}"
    "table{border-collapse:collapse;margin:1em 0;font-size:90%}th,td{border:1px solid #bbb;padding:2px 6px}"
    "th{background:#eee}code{background:#f4f4f4}figure{margin:1em 0}figure svg{max-width:100%;height:auto}";

std::string html_of_markdown(const std::string& markdown) {
  cmark_gfm_core_extensions_ensure_registered();
  std::unique_ptr<cmark_parser, decltype(&cmark_parser_free)> parser(cmark_parser_new(CMARK_OPT_DEFAULT),
                                                                     cmark_parser_free);
  if (cmark_syntax_extension* table = cmark_find_syntax_extension("table")) {
    cmark_parser_attach_syntax_extension(parser.get(), table);
  }
  cmark_parser_feed(parser.get(), markdown.data(), markdown.size());
  std::unique_ptr<cmark_node, decltype(&cmark_node_free)> document(cmark_parser_finish(parser.get()), cmark_node_free);
  char* html = cmark_render_html(document.get(), CMARK_OPT_DEFAULT, cmark_parser_get_syntax_extensions(parser.get()));
  if (!html) throw std::runtime_error("cmark-gfm could not render the report's Markdown");
  std::string out(html);
  std::free(html);
  return out;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The SVG element alone (no XML declaration), its ids and references to them prefixed.
std::string inline_svg(const std::string& svg, const std::string& prefix) {
  const auto start = svg.find("<svg");
  if (start == std::string::npos) return "";
  std::string body = svg.substr(start);
  body = std::regex_replace(body, std::regex(R"re(\bid=(['"]))re"), "id=$1" + prefix);
  body = std::regex_replace(body, std::regex(R"re(href=(['"])#)re"), "href=$1#" + prefix);
  body = std::regex_replace(body, std::regex(R"re(url\(#)re"), "url(#" + prefix);
  return body;
}

std::string escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

}  // namespace

std::string render_html_page(const std::string& title, const std::string& markdown, const fs::path& dir) {
  std::string body = html_of_markdown(markdown);
  // cmark writes an image as <img src="figures/NAME.png" alt="NAME" />.
  const std::regex image(R"re(<img src="([^"]+)\.png" alt="([^"]*)" />)re");
  std::string page;
  std::size_t figure = 0;
  auto last = body.cbegin();
  for (std::sregex_iterator it(body.begin(), body.end(), image), end; it != end; ++it) {
    page.append(last, body.cbegin() + it->position());
    const fs::path svg = dir / (it->str(1) + ".svg");
    const std::string inlined = fs::exists(svg) ? inline_svg(read_text(svg), "f" + std::to_string(++figure) + "-") : "";
    page += inlined.empty() ? it->str(0) : "<figure title=\"" + it->str(2) + "\">" + inlined + "</figure>";
    last = body.cbegin() + it->position() + it->length();
  }
  page.append(last, body.cend());
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + escape(title) +
         "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n" + page + "</body>\n</html>\n";
}

}  // namespace flowarrest::reports
