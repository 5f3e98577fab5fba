#pragma once
// Java .properties parsing, as Sweet Home 3D's catalogs need it.
#include <map>
#include <string>

namespace qnav::sim {

// Parses the text of a Java .properties file: `key=value`, `key: value` or `key value` lines,
// `#` and `!` comment lines, backslash line continuation (leading blanks of the next line are
// dropped), `\uXXXX` (surrogate pairs combined), `\t` `\n` `\r` `\f` and `\<any>` escapes.
// The bytes are decoded as UTF-8 when they form valid UTF-8 and as ISO-8859-1 otherwise (what
// Java 9+ does for resource bundles; Sweet Home 3D catalogs are ISO-8859-1). Keys and values are
// returned in UTF-8; a repeated key keeps its last value. Throws qnav::Error naming the line for
// a malformed \u escape.
std::map<std::string, std::string> parse_properties(const std::string& text);

}  // namespace qnav::sim
