#include "report/html_page.hpp"

#include "report/svg_chart.hpp"

namespace dptune::report {
namespace {

// No '<' or '&' in here: the style sheet must also be valid XML character data.
constexpr const char* kStyle = R"css(
:root {
  --fg: #1f2933; --muted: #616e7c; --line: #d9dee3; --bg: #f4f6f8; --card: #ffffff;
  --accent: #0072b2; --better: #1a7f37; --worse: #b42318;
}
* { box-sizing: border-box; }
html { -webkit-text-size-adjust: 100%; }
body {
  margin: 0; background: var(--bg); color: var(--fg);
  font: 14px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, "Liberation Sans", "DejaVu Sans", sans-serif;
}
main { max-width: 1240px; margin: 0 auto; padding: 28px 32px 56px; }
header.top { display: flex; justify-content: space-between; align-items: flex-end; gap: 24px;
  border-bottom: 2px solid var(--fg); padding-bottom: 12px; margin-bottom: 20px; }
h1 { font-size: 26px; margin: 0 0 4px; letter-spacing: -0.01em; }
h2 { font-size: 18px; margin: 34px 0 12px; padding-bottom: 6px; border-bottom: 1px solid var(--line); }
h2 .ref, figcaption .ref { color: var(--muted); font-weight: normal; font-size: 13px; }
p { margin: 6px 0 10px; }
.subtitle { color: var(--muted); }
.run-id { font: 13px ui-monospace, "DejaVu Sans Mono", "Liberation Mono", monospace; color: var(--muted); text-align: right; }
.cards { display: grid; grid-template-columns: repeat(auto-fit, minmax(165px, 1fr)); gap: 12px; }
.card { background: var(--card); border: 1px solid var(--line); border-radius: 8px; padding: 11px 14px; }
.card .label { font-size: 11.5px; color: var(--muted); text-transform: uppercase; letter-spacing: 0.05em; }
.card .value { font-size: 21px; font-weight: 600; font-variant-numeric: tabular-nums; margin-top: 2px; }
.card .detail { font-size: 12px; color: var(--muted); }
.grid2 { display: grid; grid-template-columns: 1fr 1fr; gap: 16px; }
.grid3 { display: grid; grid-template-columns: 1fr 1fr 1fr; gap: 16px; }
figure { margin: 0; background: var(--card); border: 1px solid var(--line); border-radius: 8px;
  padding: 10px 12px 8px; break-inside: avoid; page-break-inside: avoid; position: relative; }
figcaption { font-weight: 600; margin: 0 0 2px 4px; }
svg.chart { width: 100%; height: auto; display: block; }
.warning { border: 1px solid #e0b252; border-radius: 6px; background: #fff8e6; color: #5c4400;
  padding: 8px 14px; margin: 10px 0; }
.missing { border: 1px dashed #9aa5b1; border-radius: 6px; color: var(--muted); background: #fafbfc;
  padding: 28px 18px; text-align: center; margin: 8px 0; }
table { border-collapse: collapse; background: var(--card); font-variant-numeric: tabular-nums;
  border: 1px solid var(--line); border-radius: 8px; }
th, td { padding: 6px 12px; border-bottom: 1px solid var(--line); text-align: left; vertical-align: top; }
thead th { background: #eef1f4; font-size: 12.5px; text-transform: uppercase; letter-spacing: 0.04em; color: #3e4c59; }
tbody th { font-weight: 600; }
td.num, th.num { text-align: right; white-space: nowrap; }
table.metrics { width: 100%; }
table.metrics td, table.metrics th { white-space: nowrap; }
table.metrics tbody tr:hover { background: #f7f9fb; }
tr.group th { background: #f7f8fa; color: var(--muted); font-size: 12px; text-transform: uppercase; letter-spacing: 0.04em; }
.better { color: var(--better); }
.worse { color: var(--worse); }
.tables { display: grid; grid-template-columns: 1fr 1fr; gap: 16px; align-items: start; }
.tables table { width: 100%; }
pre.config { max-height: 460px; overflow: auto; background: var(--card); border: 1px solid var(--line);
  border-radius: 8px; padding: 12px 14px; margin: 0;
  font: 12px/1.4 ui-monospace, "DejaVu Sans Mono", "Liberation Mono", monospace; }
.swatch { display: inline-block; width: 18px; height: 3px; vertical-align: middle; margin-right: 6px; }
.logtoggle { position: absolute; opacity: 0; width: 1px; height: 1px; }
label.toggle-control { position: absolute; top: 9px; right: 14px; font-size: 12.5px; cursor: pointer;
  user-select: none; border: 1px solid var(--line); border-radius: 14px; padding: 2px 11px 2px 9px; background: #fff; }
label.toggle-control::before { content: ""; display: inline-block; width: 11px; height: 11px; margin-right: 6px;
  vertical-align: -1px; border: 1.5px solid #5b6470; border-radius: 3px; background: #fff; }
.logtoggle:checked ~ label.toggle-control::before { background: var(--accent); border-color: var(--accent); }
.logtoggle:focus-visible ~ label.toggle-control { outline: 2px solid var(--accent); }
.logtoggle:checked ~ .view-linear { display: none; }
.logtoggle:not(:checked) ~ .view-log { display: none; }
footer { margin-top: 40px; color: var(--muted); font-size: 12px; border-top: 1px solid var(--line); padding-top: 10px; }
@media (max-width: 900px) {
  main { padding: 16px; }
  .grid2, .grid3, .tables { grid-template-columns: 1fr; }
}
@media print {
  @page { size: A4; margin: 14mm; }
  body { background: #fff; font-size: 10pt; }
  main { max-width: none; padding: 0; }
  label.toggle-control { display: none; }
  figure, table, .card { border-color: #b8c0c8; }
  figure, table, .card, pre.config { break-inside: avoid; page-break-inside: avoid; }
  h2 { break-after: avoid; page-break-after: avoid; }
  pre.config { max-height: none; overflow: visible; }
}
)css";

}  // namespace

HtmlPage& HtmlPage::Text(const std::string& text) {
  body_ += EscapeXml(text);
  return *this;
}

std::string HtmlPage::Render() const {
  std::string o;
  o.reserve(body_.size() + 16 * 1024);
  o += "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\" xml:lang=\"en\">\n";
  o += "<head>\n<meta charset=\"utf-8\"/>\n";
  o += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n";
  o += "<meta name=\"generator\" content=\"dptune report\"/>\n";
  // An empty icon, so that a browser does not go looking for /favicon.ico.
  o += "<link rel=\"icon\" href=\"data:,\"/>\n";
  o += "<title>" + EscapeXml(title_) + "</title>\n";
  o += "<style>" + std::string(kStyle) + "</style>\n</head>\n<body>\n<main>\n";
  o += body_;
  o += "</main>\n";
  if (!data_.is_null()) {
    o += "<script type=\"application/json\" id=\"report-data\">" + JsonForScript(data_) +
         "</script>\n";
  }
  o += "</body>\n</html>\n";
  return o;
}

std::string JsonForScript(const nlohmann::json& json) {
  const std::string text = json.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    // These can only occur inside JSON strings, where \u escapes mean the same characters.
    switch (c) {
      case '<': out += "\\u003c"; break;
      case '>': out += "\\u003e"; break;
      case '&': out += "\\u0026"; break;
      default: out += c;
    }
  }
  return out;
}

std::string MissingBlock(const std::string& what, const std::string& why) {
  return "<div class=\"missing\" data-missing=\"" + EscapeXml(what) + "\"><strong>" +
         EscapeXml(what) + ":</strong> " + EscapeXml(why) + "</div>\n";
}

}  // namespace dptune::report
