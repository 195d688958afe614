#pragma once
/// The report page: one self-contained XHTML5 document (it parses as XML and as HTML), inline CSS,
/// no script that runs, no external resource.

#include <string>

#include <nlohmann/json.hpp>

namespace dptune::report {

/// Collects the page body and wraps it in the document with its style sheet.
class HtmlPage {
 public:
  explicit HtmlPage(std::string title) : title_(std::move(title)) {}

  /// Appends raw (already escaped) markup.
  HtmlPage& Raw(const std::string& markup) {
    body_ += markup;
    return *this;
  }
  /// Appends escaped text.
  HtmlPage& Text(const std::string& text);

  /// The data behind the page as <script type="application/json" id="report-data">.
  void SetData(nlohmann::json data) { data_ = std::move(data); }

  std::string Render() const;

 private:
  std::string title_;
  std::string body_;
  nlohmann::json data_;
};

/// JSON text safe inside a <script> element and in XML: <, > and & become \u escapes.
std::string JsonForScript(const nlohmann::json& json);

/// The note that stands wherever a chart or table has no data: "<what>: <why>".
std::string MissingBlock(const std::string& what, const std::string& why);

}  // namespace dptune::report
