#pragma once
// Text into the report's HTML and Markdown and the results' CSV.

#include <string>

namespace multigoal {

std::string html_escape(const std::string& s);
std::string md_escape(const std::string& s);  // for a table cell: | escaped, line breaks as spaces
std::string csv_field(const std::string& s);  // quoted when it holds , " or a line break

}  // namespace multigoal
