#pragma once
// Files that appear whole or not at all: written under a name no other writer uses (this process's
// pid and a counter), then renamed over the target. Two processes or threads writing the same file
// never share a temporary file; the last rename wins and a reader sees one whole version.
#include <functional>
#include <iosfwd>
#include <string>

namespace agglofit::engine {

// path + ".tmp.<pid>.<counter>": unique among the processes and threads of this machine.
std::string UniqueTempPath(const std::string& path);

// Writes bytes to path through a unique temporary file and a rename; throws naming the file.
void PublishFile(const std::string& path, const std::string& bytes);

// The same for a writer that streams: write(out) fills the temporary file (binary mode).
void PublishFile(const std::string& path, const std::function<void(std::ostream&)>& write);

}  // namespace agglofit::engine
