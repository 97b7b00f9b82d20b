#include "hdm/io/xml_tree.h"

#include <expat.h>

#include <climits>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"

namespace hdm {

namespace {

constexpr int kMaxDepth = 256;

struct Builder {
  XML_Parser parser = nullptr;
  std::unique_ptr<XmlElement> root;
  std::vector<XmlElement*> stack;
  bool too_deep = false;
};

std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

void XMLCALL on_start(void* data, const XML_Char* name, const XML_Char** attributes) {
  auto* b = static_cast<Builder*>(data);
  if (static_cast<int>(b->stack.size()) >= kMaxDepth) {
    b->too_deep = true;
    XML_StopParser(b->parser, XML_FALSE);
    return;
  }
  auto element = std::make_unique<XmlElement>();
  element->name = name;
  element->line = static_cast<int>(XML_GetCurrentLineNumber(b->parser));
  for (int i = 0; attributes[i] != nullptr; i += 2) element->attributes[attributes[i]] = attributes[i + 1];
  XmlElement* raw = element.get();
  if (b->stack.empty())
    b->root = std::move(element);
  else
    b->stack.back()->children.push_back(std::move(element));
  b->stack.push_back(raw);
}

void XMLCALL on_end(void* data, const XML_Char* /*name*/) {
  auto* b = static_cast<Builder*>(data);
  b->stack.back()->text = trimmed(b->stack.back()->text);
  b->stack.pop_back();
}

void XMLCALL on_text(void* data, const XML_Char* s, int length) {
  auto* b = static_cast<Builder*>(data);
  if (!b->stack.empty()) b->stack.back()->text.append(s, static_cast<std::size_t>(length));
}

}  // namespace

const XmlElement* XmlElement::child(std::string_view child_name) const {
  for (const auto& c : children)
    if (c->name == child_name) return c.get();
  return nullptr;
}

std::vector<const XmlElement*> XmlElement::children_named(std::string_view child_name) const {
  std::vector<const XmlElement*> out;
  for (const auto& c : children)
    if (c->name == child_name) out.push_back(c.get());
  return out;
}

std::string XmlElement::attribute(std::string_view key) const {
  const auto it = attributes.find(std::string(key));
  return it == attributes.end() ? std::string() : it->second;
}

std::unique_ptr<XmlElement> parse_xml(std::string_view text, const std::string& name) {
  if (text.size() > static_cast<std::size_t>(INT_MAX)) fail("{}: {} bytes is too large an XML file", name, text.size());
  Builder b;
  b.parser = XML_ParserCreate(nullptr);
  if (b.parser == nullptr) fail("{}: could not create an XML parser (out of memory)", name);
  XML_SetUserData(b.parser, &b);
  XML_SetElementHandler(b.parser, on_start, on_end);
  XML_SetCharacterDataHandler(b.parser, on_text);
  const XML_Status status = XML_Parse(b.parser, text.data(), static_cast<int>(text.size()), XML_TRUE);
  const auto line = XML_GetCurrentLineNumber(b.parser);
  const auto column = XML_GetCurrentColumnNumber(b.parser);
  const std::string what = status == XML_STATUS_ERROR ? XML_ErrorString(XML_GetErrorCode(b.parser)) : "";
  XML_ParserFree(b.parser);
  if (b.too_deep) fail("{}:{}: elements nest more than {} deep; this is not a model file", name, line, kMaxDepth);
  if (status == XML_STATUS_ERROR) fail("{}:{}:{}: not well-formed XML: {}", name, line, column, what);
  if (!b.root) fail("{}: no XML element in the file", name);
  return std::move(b.root);
}

std::unique_ptr<XmlElement> read_xml(const std::string& path) {
  return parse_xml(read_text_file(path), path);
}

}  // namespace hdm
