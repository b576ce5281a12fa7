#include "tenax/report/html_report.h"

#include <fstream>
#include <sstream>

namespace tenax {
namespace {

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

// Written here: none of the project's libraries exposes a base64 encoder for bytes (OpenCV's is
// internal to FileStorage), and the encoding is 20 lines.
std::string Base64(const std::string& in) {
  static const char* const kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    out += kAlphabet[(v >> 18) & 63], out += kAlphabet[(v >> 12) & 63], out += kAlphabet[(v >> 6) & 63],
        out += kAlphabet[v & 63];
  }
  if (i < in.size()) {
    unsigned v = static_cast<unsigned char>(in[i]) << 16;
    if (i + 1 < in.size()) v |= static_cast<unsigned char>(in[i + 1]) << 8;
    out += kAlphabet[(v >> 18) & 63], out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < in.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

void HtmlReport::AddTable(const std::string& heading, const std::vector<std::pair<std::string, std::string>>& rows) {
  sections_.push_back({heading, rows, "", ""});
}

void HtmlReport::AddImage(const std::string& heading, const std::string& png, const std::string& caption) {
  sections_.push_back({heading, {}, png, caption});
}

std::string HtmlReport::Html(const std::filesystem::path& folder) const {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" << Escape(title_) << "</title>\n"
    << "<style>body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}"
       "table{border-collapse:collapse;margin:0.5em 0}td{border:1px solid #ccc;padding:2px 8px}"
       "td:first-child{color:#555}img{max-width:100%;border:1px solid #ddd}figcaption{color:#555;font-size:90%}"
       "</style></head><body>\n<h1>"
    << Escape(title_) << "</h1>\n";
  for (const Section& s : sections_) {
    h << "<h2>" << Escape(s.heading) << "</h2>\n";
    if (!s.rows.empty()) {
      h << "<table>\n";
      for (const auto& [k, v] : s.rows) h << "<tr><td>" << Escape(k) << "</td><td>" << Escape(v) << "</td></tr>\n";
      h << "</table>\n";
    }
    if (!s.png.empty()) {
      std::ifstream in(folder / s.png, std::ios::binary);
      std::ostringstream bytes;
      bytes << in.rdbuf();
      if (!in || bytes.str().empty()) {
        h << "<p>(" << Escape(s.png) << " was not written)</p>\n";
      } else {
        h << "<figure><img alt=\"" << Escape(s.heading) << "\" src=\"data:image/png;base64," << Base64(bytes.str())
          << "\"><figcaption>" << Escape(s.caption) << " (" << Escape(s.png) << ")</figcaption></figure>\n";
      }
    }
  }
  h << "</body></html>\n";
  return h.str();
}

}  // namespace tenax
