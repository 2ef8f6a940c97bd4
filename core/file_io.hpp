// Reading files with a size limit, and writing them so that a reader never sees half a file.
//
// Every file apparatus produces is written to a temporary name in the destination folder,
// flushed to disk, and renamed over the final name; the folder is synced after the rename.
// A crash, a kill or a full disk therefore leaves either the old file or the new one, never a
// truncated mix. Disk-full and permission failures become Errors naming the file.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace apparatus::core {

// Whole file as bytes. Throws Error("file.not-found" | "file.read" | "file.too-large").
std::string readFile(const std::filesystem::path& path, std::size_t maxBytes = std::size_t(1)
                                                                               << 30);

// Atomically replaces `path` with `bytes` (temporary file, fsync, rename, fsync of the folder).
void writeFileAtomic(const std::filesystem::path& path, std::string_view bytes);

// For writers that need a file name of their own (OpenEXR, libpng): write to `path()`, then
// `commit()` syncs and renames it onto the target. Without a commit the temporary is removed.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  const std::filesystem::path& path() const { return m_temp; }
  const std::filesystem::path& target() const { return m_target; }
  void commit();

 private:
  std::filesystem::path m_target;
  std::filesystem::path m_temp;
  bool m_committed = false;
};

// Turns an errno from writing `path` into an Error with a clear message and a stable code:
// "file.disk-full" (ENOSPC, EDQUOT, EFBIG), "file.permission" (EACCES, EPERM, EROFS),
// otherwise "file.write".
[[noreturn]] void failWrite(const std::filesystem::path& path, int errnoValue);

// Creates a folder and its parents; a failure names the folder and the reason.
void createDirectories(const std::filesystem::path& dir);

}  // namespace apparatus::core
