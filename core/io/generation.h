#pragma once
// A folder whose outputs are replaced as one unit (docs/reliability.md, "Outputs written as one
// unit"). `fuse`, `mesh`, `library` and `dataset build` write their files into a new generation
// and switch it in with one rename, so that a kill, a full disk or an error at any instant leaves
// either the whole old set or the whole new one, never a mix:
//
//   FOLDER/.generations/g-000007/        the entries of one generation, fsynced before the switch
//   FOLDER/.generations/current          symlink to the live generation, replaced by one rename
//   FOLDER/NAME -> .generations/current/NAME   each entry a generation holds, a symlink made once
//
// Readers open FOLDER/NAME as before. A reader that opens several of them over a long time and
// must see one set reads them from currentGeneration(FOLDER) instead. Writers replace a file by
// rename (files.h), never in place: generations share unchanged files as hard links. A file a
// later command replaces by rename (saveScene) stops being a link; the next generation takes it in
// as it is then.
#include <string>
#include <vector>

namespace vklabel::io {

// What the new generation holds besides what was written into dir(): the live generation's other
// entries (a command that rewrites some of the outputs), or nothing (one that writes all of them:
// entries it no longer writes disappear).
enum class CarryOver { Others, Nothing };

class Generation {
 public:
  // Creates the folder if needed and locks it against other writers (a second one is refused,
  // naming the folder); removes generations that killed or failed runs left behind. Throws
  // vklabel::Error naming the folder when it cannot be created or written.
  explicit Generation(const std::string& folder, CarryOver carry = CarryOver::Others);
  ~Generation();  // not committed: the new generation is removed and the folder is as it was
  Generation(const Generation&) = delete;
  Generation& operator=(const Generation&) = delete;

  const std::string& folder() const { return folder_; }
  // The new generation's folder: write the folder's new entries (files or folders) here.
  const std::string& dir() const { return dir_; }
  std::string path(const std::string& name) const;

  // Switches the folder to the new generation: every entry of dir(), plus (CarryOver::Others)
  // those of the live one that dir() lacks, shared as hard links. Everything is fsynced before
  // the one rename that switches; the old generation is removed after it. Throws on a write
  // error before the switch (the folder stays as it was).
  void commit();
  bool committed() const { return committed_; }

 private:
  void switchTo();  // commit's steps

  std::string folder_, generations_, dir_;
  std::string live_;  // the live generation's name (g-NNNNNN), empty when the folder has none
  int next_id_ = 0;
  CarryOver carry_;
  int lock_fd_ = -1;
  bool committed_ = false;
};

// The folder the live generation's entries are in (absolute): FOLDER/.generations/g-NNNNNN, or
// FOLDER itself when it has no generation.
std::string currentGeneration(const std::string& folder);

// The entries of the live generation (sorted); empty when the folder has none.
std::vector<std::string> generationEntries(const std::string& folder);

}  // namespace vklabel::io
