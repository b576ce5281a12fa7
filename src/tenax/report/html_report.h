#pragma once
// One self-contained HTML page for a run: a title, a table of headline figures, a table of events
// and the run's PNG plots embedded (base64 data URIs), so the page can be mailed or archived alone.
//
//   HtmlReport r("tenax explore: default world");
//   r.AddFigures({{"terminated by", "completeness"}, ...});
//   r.AddImage("Top view", "plots/topdown.png", "caption");
//   WriteFileAtomically(out / "report.html", r.Html(out));

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace tenax {

class HtmlReport {
 public:
  explicit HtmlReport(std::string title) : title_(std::move(title)) {}
  // A two-column table of (name, value) rows under `heading`.
  void AddTable(const std::string& heading, const std::vector<std::pair<std::string, std::string>>& rows);
  // An image (a PNG relative to the folder passed to Html), with a caption; a missing file is
  // reported in the page, not an error.
  void AddImage(const std::string& heading, const std::string& png, const std::string& caption);
  std::string Html(const std::filesystem::path& folder) const;

 private:
  struct Section {
    std::string heading;
    std::vector<std::pair<std::string, std::string>> rows;
    std::string png, caption;
  };
  std::string title_;
  std::vector<Section> sections_;
};

// RFC 4648 base64 of bytes (no line breaks).
std::string Base64(const std::string& bytes);

}  // namespace tenax
