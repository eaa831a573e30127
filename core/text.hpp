#pragma once
/// Escaping for the report writers (HTML and JSON).
#include <string>

namespace st::core {

/// Escapes <, >, & and " for HTML text and attributes.
std::string html_escape(const std::string& s);
/// Escapes a string for a JSON string literal (without the quotes).
std::string json_escape(const std::string& s);

}  // namespace st::core
