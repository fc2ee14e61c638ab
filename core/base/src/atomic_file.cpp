#include "drilos/base/atomic_file.hpp"

#include <unistd.h>

#include <fstream>
#include <system_error>

#include "drilos/base/error.hpp"

namespace drilos {

AtomicFile::AtomicFile(std::filesystem::path final_path) : final_(std::move(final_path)) {
  temp_ = final_;
  temp_ += ".tmp." + std::to_string(::getpid());
  if (final_.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(final_.parent_path(), ec);
    if (ec) fail(final_.string(), "", "cannot create the parent folder (" + ec.message() + ")", "");
  }
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
  }
}

void AtomicFile::commit() {
  std::error_code ec;
  std::filesystem::rename(temp_, final_, ec);
  if (ec) fail(final_.string(), "", "cannot rename " + temp_.string() + " (" + ec.message() + ")", "");
  committed_ = true;
}

void write_text_atomic(const std::filesystem::path& path, const std::string& text) {
  AtomicFile out(path);
  {
    std::ofstream f(out.temp_path(), std::ios::binary);
    if (!f) fail(out.temp_path().string(), "", "cannot open for writing", "");
    f << text;
    f.flush();
    if (!f) fail(out.temp_path().string(), "", "write failed", "");
  }
  out.commit();
}

}  // namespace drilos
