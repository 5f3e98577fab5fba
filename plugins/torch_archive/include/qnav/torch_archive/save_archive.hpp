#pragma once
// How every learned stage writes a LibTorch archive (a checkpoint, an optimiser's state):
// into a temporary file renamed into place, so a killed run never leaves half a file where a
// resume or a plugin would read it, and with an error that names the file. Header-only, for
// the torch translation units of the learned plugins (it includes <torch/torch.h>).
#include <torch/torch.h>

#include <filesystem>
#include <string>

#include "qnav/error.hpp"

namespace qnav {

inline void save_archive(torch::serialize::OutputArchive& archive, const std::filesystem::path& file) {
  if (!file.parent_path().empty()) std::filesystem::create_directories(file.parent_path());
  const std::filesystem::path tmp = file.string() + ".tmp";
  try {
    archive.save_to(tmp.string());
  } catch (const c10::Error& e) {
    throw Error(file.string() + ": cannot write: " + e.what_without_backtrace());
  }
  std::filesystem::rename(tmp, file);
}

}  // namespace qnav
