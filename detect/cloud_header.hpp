// Header checks done before PCL parses a file: PCL's readers crash on some
// malformed headers (a garbage .pcd segfaults PCDReader), so Dome validates
// the header itself and reports a dome::Error naming the file and problem.
#pragma once

#include <string>

namespace dome::detect {

// PCD: FIELDS/SIZE/TYPE/COUNT agree, WIDTH x HEIGHT = POINTS > 0, DATA is
// ascii, binary or binary_compressed, and a binary body is long enough.
void check_pcd_header(const std::string& path);
// PLY: the magic, a format line, a vertex element with a count and
// properties, end_header; binary bodies long enough for the vertices.
void check_ply_header(const std::string& path);

}  // namespace dome::detect
