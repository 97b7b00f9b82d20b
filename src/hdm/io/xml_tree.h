#pragma once
// A small XML element tree, parsed by expat, for the model formats hdm reads (OpenSim .osim). Elements
// keep their name, attributes, the text directly inside them (trimmed) and their children in order;
// comments and processing instructions are dropped. A malformed document is an hdm::Error naming the
// file, line and column, and what expat found.
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace hdm {

struct XmlElement {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::string text;  // character data directly inside, whitespace-trimmed at both ends
  int line = 0;      // where the start tag is, 1-based
  std::vector<std::unique_ptr<XmlElement>> children;

  // The first child of that name, or nullptr.
  [[nodiscard]] const XmlElement* child(std::string_view child_name) const;
  // Every child of that name, in document order.
  [[nodiscard]] std::vector<const XmlElement*> children_named(std::string_view child_name) const;
  // The attribute, or "" when absent.
  [[nodiscard]] std::string attribute(std::string_view key) const;
};

// The document's root element. `name` is used in error messages (a path, normally).
std::unique_ptr<XmlElement> parse_xml(std::string_view text, const std::string& name);
std::unique_ptr<XmlElement> read_xml(const std::string& path);

}  // namespace hdm
