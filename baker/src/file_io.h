// Internal helpers shared by the importers.
#pragma once

#include <string>
#include <vector>

#include "shellik/status.h"

namespace shellik::baker::detail {

// The path as it appears in messages: the whole path when it is short, else
// ".../<file name>" so that the file name survives Status's fixed buffer.
std::string display_name(const std::string& path);

// Reads a whole regular file. Errors (kInvalidArgument) say whether the file
// does not exist, is not a regular file or could not be read.
Status read_whole_file(const std::string& path, std::vector<unsigned char>* bytes);

}  // namespace shellik::baker::detail
