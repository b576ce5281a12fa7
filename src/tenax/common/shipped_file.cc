#include "tenax/common/shipped_file.h"

namespace fs = std::filesystem;

namespace tenax {

fs::path FindShippedFile(const std::string& relative) {
  const fs::path p(relative);
  if (p.is_absolute() || fs::exists(p)) return p;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (const fs::path& base : {exe.parent_path() / ".." / "share" / "tenax", exe.parent_path() / ".."}) {
      if (fs::exists(base / p)) return base / p;
    }
  }
#ifdef TENAX_SOURCE_ROOT
  if (fs::exists(fs::path(TENAX_SOURCE_ROOT) / p)) return fs::path(TENAX_SOURCE_ROOT) / p;
#endif
  return p;
}

}  // namespace tenax
