#pragma once

#include <string>

namespace strata {

// Walks the header(s) of an OpenEXR file (the layout of "OpenEXR File Layout", OpenEXR 2.0 and
// later) without decoding anything, and throws Error("<what>") when OpenEXR 3.1 would allocate
// or read what the file cannot hold:
//   - the magic number 76 2f 31 01, file format version 2 and only the flags 0x200 (single-part
//     tiled), 0x400 (long names), 0x800 (deep data) and 0x1000 (multipart), 0x200 alone;
//   - every attribute of every header (a multipart file's headers end with an empty one): name and
//     type 1 to 31 bytes (255 with the long names flag) ended by NUL, a size that is not
//     negative and does not run past the end of the file; the predefined types of fixed size
//     (box2i, v2f, compression, ...) exactly that size; string vectors and previews within
//     their attribute;
//   - channels (chlist: names, pixel types 0 to 2, sampling >= 1, not empty), compression
//     (0 to 9) and dataWindow (box2i, max >= min) in every header, tiles (sizes >= 1, known
//     modes) in tiled parts; displayWindow (max >= min), lineOrder (0 to 2) and tiles wherever
//     present;
//   - the pixels the data window claims (width x height x bytes per pixel, 64 bits) and one
//     tile's pixels against the allocation limit (core/limits.h);
//   - the chunk offset tables (chunkCount, or the chunks of the data window at the
//     compression's lines per block, or its tiles over every level) within the file.
// OpenEXR trusts the sizes a header claims (a string attribute claiming 1.6 GB is allocated
// and zero-filled before the read fails), so the image reader runs this before OpenEXR opens
// the file. Deep and multipart files get the same walk and limits; whether Strata can
// read their pixels is decided afterwards. Example:
//   "header: attribute 'comment' (type 'string') claims 1634702183 bytes, the file holds only
//    159 bytes after its size"
void checkExrFile(const std::string& path);

}  // namespace strata
