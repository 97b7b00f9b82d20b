#pragma once
// Text made safe for HTML5 and XML (inline SVG): the five markup characters become entities, control
// characters that XML forbids and bytes that are not valid UTF-8 become U+FFFD, so any label from any
// file (a C3D marker name, a parameter value) yields a well-formed document.
#include <string>
#include <string_view>

namespace hdm::report {

// & < > " ' become &amp; &lt; &gt; &quot; &#39;; usable in text and in quoted attribute values.
std::string escape(std::string_view text);

}  // namespace hdm::report
