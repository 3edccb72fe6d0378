// A report's README.md as one self-contained page: the tables rendered, each figure's SVG
// inline with its ids kept apart from the other figures', and nothing fetched.
#include "reports/html_page.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/test_support.h"

namespace flowarrest {
namespace {

namespace fs = std::filesystem;

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(HtmlPage, TablesRenderedAndFiguresInlineWithTheirOwnIds) {
  const fs::path dir = testing::scratch_dir("html_page");
  fs::create_directories(dir / "figures");
  const std::string svg =
      "<?xml version=\"1.0\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\">"
      "<defs><path id='gpPt0' d='M0,0'/></defs><use xlink:href='#gpPt0'/><rect fill=\"url(#grad)\"/></svg>\n";
  std::ofstream(dir / "figures" / "a.svg") << svg;
  std::ofstream(dir / "figures" / "b.svg") << svg;
  const std::string markdown =
      "# Campaign <x>\n\n| mu_s | mu_c |\n|---:|---|\n| 0.3 | 0.376 |\n| 0 | 0.13 |\n\n"
      "![a](figures/a.png)\n\n![b](figures/b.png)\n\n![c](figures/c.png)\n";
  const std::string page = reports::render_html_page("Campaign <x>", markdown, dir);

  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(page.find("<title>Campaign &lt;x&gt;</title>"), std::string::npos);
  EXPECT_EQ(count(page, "<table>"), 1u);
  EXPECT_EQ(count(page, "<tr>"), 3u) << page;
  EXPECT_NE(page.find("<td align=\"right\">0.3</td>"), std::string::npos) << page;
  EXPECT_EQ(count(page, "<svg"), 2u) << "a and b inline";
  EXPECT_EQ(page.find("<?xml"), std::string::npos);
  EXPECT_NE(page.find("id='f1-gpPt0'"), std::string::npos);
  EXPECT_NE(page.find("xlink:href='#f2-gpPt0'"), std::string::npos) << "each figure's references to its own ids";
  EXPECT_NE(page.find("url(#f1-grad)"), std::string::npos);
  EXPECT_NE(page.find("<img src=\"figures/c.png\""), std::string::npos) << "a figure without an SVG stays an image";
  EXPECT_EQ(page.find("<script"), std::string::npos);
}

}  // namespace
}  // namespace flowarrest
