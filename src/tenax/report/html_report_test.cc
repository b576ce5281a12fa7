#include "tenax/report/html_report.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

namespace tenax {
namespace {

TEST(HtmlReport, Base64KnownVectors) {  // RFC 4648 section 10
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(Base64(std::string("\xff\x00\x10", 3)), "/wAQ");
}

TEST(HtmlReport, EmbedsImagesAndEscapesText) {
  const auto dir = std::filesystem::temp_directory_path() / "tenax_html_report_test";
  std::filesystem::create_directories(dir / "plots");
  std::ofstream(dir / "plots" / "a.png", std::ios::binary) << "PNGDATA";
  HtmlReport r("run <1>");
  r.AddTable("Figures", {{"collisions", "0"}, {"a & b", "<x>"}});
  r.AddImage("Picture", "plots/a.png", "a caption");
  r.AddImage("Missing", "plots/none.png", "");
  const std::string html = r.Html(dir);
  EXPECT_NE(html.find("<title>run &lt;1&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("a &amp; b</td><td>&lt;x&gt;"), std::string::npos);
  EXPECT_NE(html.find("data:image/png;base64," + Base64("PNGDATA")), std::string::npos);
  EXPECT_NE(html.find("plots/none.png was not written"), std::string::npos);
}

}  // namespace
}  // namespace tenax
