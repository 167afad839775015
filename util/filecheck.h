// Checks on the paths a tool is given, shared so that every tool refuses the
// same things in the same words.
#pragma once

#include <string>
#include <string_view>

#include "util/error.h"

namespace shl {

// For readers that must read a whole file: refuses a directory ("<path>: is a
// directory") and anything else that is not a regular file ("<path>: not a
// regular file (a character device)"): /dev/zero would never end, a FIFO
// would block. A path that cannot be looked up gives "<path>: cannot open:
// <reason>". Symlinks are followed.
Status CheckRegularFile(const std::string& path);
// The same reason without the path ("is a directory"), empty for a regular
// file: for callers that report the path their own way (file:line:col).
std::string WhyNotRegularFile(const std::string& path);

// Refuses to write `output` over `input` ("<output>: input and output are
// the same file"), comparing device and inode so that "./a.ptc", a symlink
// or a hard link to a.ptc count as a.ptc. An output that does not exist yet,
// or an input that cannot be looked up (its reader reports that), passes.
Status CheckNotSameFile(const std::string& input, const std::string& output);

// Bytes of a file quoted in a one-line message: printable ASCII as is,
// everything else (control characters, binary, UTF-8) as \xNN, so that a
// binary file named by mistake cannot write escape sequences to the terminal.
std::string PrintableText(std::string_view bytes);

}  // namespace shl
