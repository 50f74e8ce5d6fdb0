#include "file_io.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <utility>

namespace shellik::baker::detail {

std::string display_name(const std::string& path) {
  constexpr std::size_t kMaxShown = 96;
  if (path.size() <= kMaxShown) return path;
  std::string name = std::filesystem::path(path).filename().string();
  if (name.size() > kMaxShown - 4) name = name.substr(name.size() - (kMaxShown - 4));
  return ".../" + name;
}

Status read_whole_file(const std::string& path, std::vector<unsigned char>* bytes) {
  const std::string shown = display_name(path);
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(st)) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: file does not exist", shown.c_str());
  }
  if (!std::filesystem::is_regular_file(st)) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: not a regular file", shown.c_str());
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: cannot open for reading (%s)",
                         shown.c_str(), std::strerror(errno));
  }
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size < 0 || !in) {
    return Status::error(ErrorCode::kInvalidArgument, "%s: cannot determine the file size",
                         shown.c_str());
  }
  std::vector<unsigned char> data(static_cast<std::size_t>(size));
  if (size > 0) {
    in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(size));
    if (in.gcount() != static_cast<std::streamsize>(size)) {
      return Status::error(ErrorCode::kInvalidArgument, "%s: read error after %lld of %lld bytes",
                           shown.c_str(), static_cast<long long>(in.gcount()),
                           static_cast<long long>(size));
    }
  }
  *bytes = std::move(data);
  return Status::ok_status();
}

}  // namespace shellik::baker::detail
