#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace strata {

class Network;

// The one way Strata writes a file: images, statistics, workspaces, meshes, volumes. Every file
// format is encoded into memory first, so this is the only place that talks to the file system
// and every failure (a full disk, a missing folder, a read-only file system) is seen here.
//
// A regular target (or one that does not exist yet) is written to a temporary file in the same
// folder, every write and the close checked, fsync'ed, and renamed over the target: a reader
// sees the old file or the new one, never a part. On any error the temporary file is removed and
// the previous file is untouched. While a temporary file exists, SIGINT, SIGTERM, SIGHUP and
// SIGQUIT remove it before the signal takes its usual course, and temporary files that a dead
// process left in a folder are removed the first time this process writes there.
//
// A character device or a FIFO (`--stats /dev/stdout`, `/dev/null`, a pipe to another program)
// is written directly and never replaced; a FIFO nobody reads is an error rather than a hang.
// A symbolic link is followed, so the file it points to is replaced and the link kept. Anything
// else (a folder, a socket, a block device) is refused.
//
// Throws Error "cannot write '<target>': <the system's reason>".
void writeOutputFile(const std::filesystem::path& target, std::string_view bytes);

// Creates the folders leading to `target` (a writer's sub-folders of the output folder); throws
// Error "<who>: cannot create folder '<folder>': <the system's reason>".
void createFoldersFor(const std::filesystem::path& target, const std::string& who);

// The folders a network's writers may write into: the output folder, against which relative
// names are resolved, and further folders the user named (`strata run --allow-write DIR`).
// A name that leads outside all of them (an absolute path elsewhere, `../x`, a symbolic link
// out) is refused, so a workspace cannot write where its user did not say.
class OutputPlaces {
public:
    OutputPlaces();  // the output folder "out" in the current folder

    // The places of `network`, or the default ones for a processor outside any network.
    static const OutputPlaces& of(const Network* network);

    void setDirectory(std::filesystem::path directory);
    const std::filesystem::path& directory() const { return directory_; }
    void allow(std::filesystem::path directory);
    const std::vector<std::filesystem::path>& allowed() const { return allowed_; }

    // The absolute, normalised target for `name`; throws Error
    // "<who>: '<name>' is outside the output folder '<dir>' ...".
    std::filesystem::path resolve(const std::string& name, const std::string& who) const;

private:
    std::filesystem::path directory_;
    std::vector<std::filesystem::path> allowed_;
};

}  // namespace strata
