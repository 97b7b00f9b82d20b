#pragma once
// A tiny XML well-formedness checker for the report tests: balanced and properly nested tags, quoted
// attributes without '<', entities that XML knows, no stray '<' or '&' in text, one root element.
// Enough to catch what a string-built document gets wrong; not a validating parser.
#include <fmt/format.h>

#include <cctype>
#include <string>
#include <string_view>
#include <vector>

namespace hdm::report::test {

// Empty when well-formed, otherwise what is wrong and at which byte.
inline std::string xml_problem(std::string_view doc) {
  std::vector<std::string> open;
  int roots = 0;
  const auto name_char = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':' || c == '.'; };
  const auto check_entity = [&](std::size_t i) -> std::string {
    const std::size_t semi = doc.find(';', i);
    if (semi == std::string_view::npos || semi - i > 10) return fmt::format("byte {}: '&' without an entity", i);
    const std::string_view e = doc.substr(i + 1, semi - i - 1);
    if (e == "amp" || e == "lt" || e == "gt" || e == "quot" || e == "apos") return "";
    if (e.size() > 1 && e[0] == '#') return "";
    return fmt::format("byte {}: unknown entity &{};", i, e);
  };
  std::size_t i = 0;
  while (i < doc.size()) {
    const char c = doc[i];
    if (c == '&') {
      if (auto p = check_entity(i); !p.empty()) return p;
      ++i;
      continue;
    }
    if (c != '<') {
      if (open.empty() && !std::isspace(static_cast<unsigned char>(c))) return fmt::format("byte {}: text outside the root element", i);
      ++i;
      continue;
    }
    if (doc.substr(i, 4) == "<!--") {
      const std::size_t end = doc.find("-->", i);
      if (end == std::string_view::npos) return fmt::format("byte {}: unterminated comment", i);
      i = end + 3;
      continue;
    }
    if (doc.substr(i, 2) == "<!" || doc.substr(i, 2) == "<?") {
      if (!open.empty() || roots > 0) return fmt::format("byte {}: declaration inside the document", i);
      const std::size_t end = doc.find('>', i);
      if (end == std::string_view::npos) return fmt::format("byte {}: unterminated declaration", i);
      i = end + 1;
      continue;
    }
    const bool closing = i + 1 < doc.size() && doc[i + 1] == '/';
    std::size_t j = i + (closing ? 2 : 1);
    const std::size_t name_start = j;
    while (j < doc.size() && name_char(doc[j])) ++j;
    const std::string name(doc.substr(name_start, j - name_start));
    if (name.empty() || std::isdigit(static_cast<unsigned char>(name[0]))) return fmt::format("byte {}: '<' not starting a tag", i);
    if (closing) {
      while (j < doc.size() && std::isspace(static_cast<unsigned char>(doc[j]))) ++j;
      if (j >= doc.size() || doc[j] != '>') return fmt::format("byte {}: malformed closing tag </{}", i, name);
      if (open.empty() || open.back() != name)
        return fmt::format("byte {}: </{}> closes <{}>", i, name, open.empty() ? std::string("nothing") : open.back());
      open.pop_back();
      i = j + 1;
      continue;
    }
    // Attributes.
    std::vector<std::string> seen;
    for (;;) {
      const std::size_t before = j;
      while (j < doc.size() && std::isspace(static_cast<unsigned char>(doc[j]))) ++j;
      if (j >= doc.size()) return fmt::format("byte {}: unterminated tag <{}", i, name);
      if (doc[j] == '>' || doc.substr(j, 2) == "/>") break;
      if (j == before) return fmt::format("byte {}: attributes of <{}> need a space between them", j, name);
      const std::size_t a = j;
      while (j < doc.size() && name_char(doc[j])) ++j;
      const std::string attribute(doc.substr(a, j - a));
      if (attribute.empty()) return fmt::format("byte {}: bad character in tag <{}>", j, name);
      for (const auto& s : seen)
        if (s == attribute) return fmt::format("byte {}: duplicate attribute {} in <{}>", a, attribute, name);
      seen.push_back(attribute);
      if (j >= doc.size() || doc[j] != '=') return fmt::format("byte {}: attribute {} of <{}> has no value", j, attribute, name);
      ++j;
      if (j >= doc.size() || (doc[j] != '"' && doc[j] != '\'')) return fmt::format("byte {}: attribute {} is not quoted", j, attribute);
      const char quote = doc[j];
      const std::size_t end = doc.find(quote, j + 1);
      if (end == std::string_view::npos) return fmt::format("byte {}: unterminated attribute {}", j, attribute);
      for (std::size_t k = j + 1; k < end; ++k) {
        if (doc[k] == '<') return fmt::format("byte {}: '<' inside attribute {}", k, attribute);
        if (doc[k] == '&')
          if (auto p = check_entity(k); !p.empty()) return p;
      }
      j = end + 1;
    }
    const bool self_closing = doc[j] == '/';
    if (open.empty()) {
      if (++roots > 1) return fmt::format("byte {}: a second root element <{}>", i, name);
    }
    if (!self_closing) open.push_back(name);
    i = j + (self_closing ? 2 : 1);
  }
  if (!open.empty()) return fmt::format("end of document: <{}> is never closed", open.back());
  if (roots == 0) return "no root element";
  return "";
}

}  // namespace hdm::report::test
