#pragma once
#include <string_view>

namespace silodem {

/// Replaces path with contents atomically (path.tmp, then rename), so a reader or a crash
/// sees the old file or the new one, never half of one. Throws naming the file.
void write_file_atomically(const std::string& path, std::string_view contents);

}  // namespace silodem
