#pragma once
// The staging folders and temporary files this process is writing, for remove_staging_on_signal()
// (output_folder.h). A fixed table of slots filled and cleared with atomics, so a signal handler can
// read it at any moment without a lock or an allocation.
namespace hdm::detail {

// Records `path` (absolute or relative to the working folder; a folder when is_folder) and returns
// its slot, or -1 when the table is full or the path too long (it is then left to the next run).
int register_staging(const char* path, bool is_folder) noexcept;
// Clears a slot from register_staging; -1 is ignored.
void unregister_staging(int slot) noexcept;

}  // namespace hdm::detail
