#pragma once
// A report's README.md as one self-contained web page, index.html, for a researcher who opens
// a report by double-clicking: the Markdown rendered by cmark-gfm (GitHub's tables), and each
// figure drawn inline from its SVG, so that the page reads offline and fetches nothing. No
// script is in it.
#include <filesystem>
#include <string>

namespace flowarrest::reports {

// The page of `markdown`, whose images `DIR/NAME.png` are replaced by `dir/DIR/NAME.svg` inline
// where that file exists (ids prefixed per figure, since several SVGs share one document).
std::string render_html_page(const std::string& title, const std::string& markdown, const std::filesystem::path& dir);

}  // namespace flowarrest::reports
