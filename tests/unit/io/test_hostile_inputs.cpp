// Hostile and broken files for every reader (issue 17): headers that claim more than can be
// allocated or than the file holds, sizes whose product overflows, data files that are FIFOs,
// devices or folders, legacy VTK files cut inside their cells, and every format cut short or
// with flipped bytes. Each must end in a strata::Error that names the file and the claim (or
// in a valid result), never in a crash, a hang or std::bad_alloc.

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkHexahedron.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPLYWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataWriter.h>
#include <vtkSTLWriter.h>
#include <vtkSmartPointer.h>
#include <vtkStructuredPointsWriter.h>
#include <vtkTriangleFilter.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridWriter.h>
#include <vtkXMLImageDataWriter.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <future>
#include <iostream>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <typeinfo>
#include <vector>

#ifdef STRATA_HAVE_ZLIB
#include <zlib.h>
#endif

#include "core/limits.h"
#include "core/logging.h"
#include "data/volume.h"
#include "io/cube_reader.h"
#include "io/mesh_reader.h"
#include "io/nrrd_reader.h"
#include "io/opendx_reader.h"
#include "io/pdb_reader.h"
#include "io/reader_support.h"
#include "io/volume_reader.h"
#include "io/vtk_mesh_reader.h"
#include "io_test_support.h"

namespace strata {
namespace {

using test::errorMessage;
using test::TempDir;
using test::writeText;

using test::ScopedEnv;

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

// Every part must appear in the message; the message must be one line.
void expectParts(const std::string& message, const std::vector<std::string>& parts) {
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    for (const auto& part : parts) {
        EXPECT_TRUE(contains(message, part)) << "missing '" << part << "' in: " << message;
    }
}

// Reads a file of any format Strata knows, by the registry its extension is in (a name with
// "mesh" in it picks the mesh reader where both read the extension: .vtk, .vtu).
void readAny(const std::string& path) {
    const std::string ext = lowerExtension(path);
    const bool mesh = MeshFormats::forExtension(ext).has_value();
    const bool volume = VolumeFormats::forExtension(ext).has_value();
    if (ext == ".pdb" || ext == ".pqr") {
        readMolecule(path);
    } else if (mesh && (!volume || path.find("mesh") != std::string::npos)) {
        readMesh(path);
    } else {
        readVolume(path, "");
    }
}

// The message of the Error a read throws; anything else thrown fails the test.
std::string readError(const std::string& path) {
    try {
        readAny(path);
    } catch (const Error& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "not a strata::Error: " << typeid(e).name() << ": " << e.what();
        return {};
    }
    ADD_FAILURE() << "expected a strata::Error reading " << path;
    return {};
}

// Runs `read` and fails (instead of hanging) when it does not return within a few seconds.
// A reader blocked on a FIFO is released by opening the FIFO for writing; one that cannot be
// released aborts the test binary, which still fails the run rather than stalling it.
std::string errorWithin(const std::function<void()>& read, const std::string& fifo = "") {
    std::packaged_task<std::string()> task([&] { return errorMessage(read); });
    std::future<std::string> result = task.get_future();
    std::thread worker(std::move(task));
    if (result.wait_for(std::chrono::seconds(5)) != std::future_status::ready) {
        ADD_FAILURE() << "the read did not return within 5 s";
        if (!fifo.empty()) {
            const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
            if (fd >= 0) {
                ::close(fd);
            }
        }
        if (result.wait_for(std::chrono::seconds(5)) != std::future_status::ready) {
            std::cerr << "the read hangs; aborting\n";
            std::abort();
        }
    }
    worker.join();
    return result.get();
}

std::string readFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

const std::string kNrrdHead = "NRRD0004\ntype: float\ndimension: 3\n";

// ---------------------------------------------------------------------------------------------
// core/limits.h

TEST(Limits, ByteCountsAndTheirText) {
    EXPECT_EQ(parseByteCount("4096"), 4096u);
    EXPECT_EQ(parseByteCount(" 512M "), 512ull << 20);
    EXPECT_EQ(parseByteCount("4G"), 4ull << 30);
    EXPECT_EQ(parseByteCount("4gib"), 4ull << 30);
    EXPECT_EQ(parseByteCount("4GB"), 4ull << 30);
    EXPECT_EQ(parseByteCount("1.5K"), 1536u);
    EXPECT_EQ(parseByteCount("2T"), 2ull << 40);
    for (const char* bad : {"", "x", "12X", "-1", "0", "1e30", "4 G B", "G"}) {
        EXPECT_FALSE(parseByteCount(bad)) << bad;
    }
    EXPECT_EQ(formatBytes(900), "900 bytes");
    EXPECT_EQ(formatBytes(1536), "1.5 KiB");
    EXPECT_EQ(formatBytes(6ull << 30), "6.0 GiB");
    EXPECT_EQ(formatCount(999999), "999999");
    EXPECT_EQ(formatCount(4000000000000000ull), "4e15");
    EXPECT_EQ(formatCount(48000000000ull), "4.8e10");
    EXPECT_EQ(checkedMultiply(1ull << 32, 1ull << 31), 1ull << 63);
    EXPECT_FALSE(checkedMultiply(1ull << 32, 1ull << 32));
    EXPECT_FALSE(checkedAdd(~0ull, 1));
}

TEST(Limits, SizeClaimsKeepTheirArithmetic) {
    SizeClaim claim;
    claim.times(100000).times(100000).times(100000, "voxels").times(4, "bytes");
    EXPECT_FALSE(claim.overflows());
    EXPECT_EQ(claim.value(), 4000000000000000ull);
    EXPECT_EQ(claim.describe(), "100000 x 100000 x 100000 voxels x 4 bytes = 4e15 bytes");
    SizeClaim huge;
    huge.times(1 << 20).times(1 << 20).times(1 << 20, "values").times(32, "bytes");
    EXPECT_TRUE(huge.overflows());
    EXPECT_EQ(*allocationProblem(huge),
              "header claims 1048576 x 1048576 x 1048576 values x 32 bytes, which overflows 64 "
              "bits");
}

TEST(Limits, AllocationLimitFromTheEnvironmentOrPhysicalMemory) {
    {
        ScopedEnv env("STRATA_MAX_ALLOCATION", "512M");
        EXPECT_EQ(allocationLimitBytes(), 512ull << 20);
        SizeClaim claim;
        claim.times(100000).times(100000).times(100000, "voxels").times(4, "bytes");
        EXPECT_EQ(*allocationProblem(claim),
                  "header claims 100000 x 100000 x 100000 voxels x 4 bytes = 4e15 bytes, more "
                  "than the allocation limit of 512.0 MiB; set STRATA_MAX_ALLOCATION to raise it");
        EXPECT_FALSE(allocationProblem(SizeClaim().times(512ull << 20, "bytes")));
    }
    {
        ScopedEnv env("STRATA_MAX_ALLOCATION", "lots");
        try {
            allocationLimitBytes();
            ADD_FAILURE() << "expected a UsageError";
        } catch (const UsageError& e) {
            EXPECT_STREQ(e.what(),
                         "STRATA_MAX_ALLOCATION: 'lots' is not a byte count (examples: 1000000, "
                         "512M, 4G)");
        }
    }
    ScopedEnv env("STRATA_MAX_ALLOCATION", "");
    const auto physical = static_cast<std::uint64_t>(sysconf(_SC_PHYS_PAGES)) *
                          static_cast<std::uint64_t>(sysconf(_SC_PAGESIZE));
    EXPECT_EQ(allocationLimitBytes(), physical / 4);
}

// ---------------------------------------------------------------------------------------------
// data/volume.h

TEST(VolumeStatistics, NeverReadMissingOrShortData) {
    Volume empty;
    empty.updateStatistics();  // dimensions 0: nothing to read
    EXPECT_EQ(empty.valueRange, glm::dvec2(0.0));
    Volume v;
    v.dimensions = glm::ivec3(64, 64, 64);
    v.updateStatistics();  // no bytes at all
    EXPECT_EQ(v.valueRange, glm::dvec2(0.0));
    EXPECT_EQ(v.nonFiniteCount, 0u);
    v.bytes.resize(10);  // far fewer than the dimensions call for
    v.updateStatistics();
    EXPECT_EQ(v.valueRange, glm::dvec2(0.0));
    EXPECT_EQ(errorMessage([&] { v.validate("test"); }),
              "test: invalid volume: 10 bytes, expected 1048576");
    v.dimensions = glm::ivec3(2147483647);
    v.components = 4;
    EXPECT_FALSE(v.expectedBytes());
    v.updateStatistics();
    EXPECT_EQ(errorMessage([&] { v.validate("test"); }),
              "test: invalid volume: 2147483647x2147483647x2147483647 x 4 components is more "
              "than 2^64 bytes");
}

// ---------------------------------------------------------------------------------------------
// NRRD

// The sizes that crashed: 4 x 2^20 x 2^20 x 2^20 doubles is 2^65 bytes, which wrapped to 0, so
// the (empty) data passed the length check and Volume::updateStatistics read a null pointer.
TEST(HostileNrrd, OverflowingSizes) {
    TempDir dir;
    const std::string path = dir.file("overflow.nrrd");
    writeText(path,
              "NRRD0004\ntype: double\ndimension: 4\nsizes: 4 1048576 1048576 1048576\n"
              "endian: little\nencoding: raw\n\n");
    EXPECT_EQ(errorMessage([&] { readNrrd(path, ""); }),
              "VolumeSource: '" + path +
                  "': line 4: header claims 4 x 1048576 x 1048576 x 1048576 values x 8 bytes, "
                  "which overflows 64 bits");
}

TEST(HostileNrrd, HugeClaimsInEveryEncoding) {
    TempDir dir;
    const std::string sizes = "sizes: 100000 100000 100000\nendian: little\n";
    // Raw: the exact bytes the claim needs against those the file holds.
    const std::string raw = dir.file("raw.nrrd");
    writeText(raw, kNrrdHead + sizes + "encoding: raw\n\n0123456789");
    EXPECT_EQ(errorMessage([&] { readNrrd(raw, ""); }),
              "VolumeSource: '" + raw +
                  "': the raw data holds 10 bytes, expected 4000000000000000 (the file is "
                  "truncated)");
    // Text: a value takes a character at least, so the claim fails before it is allocated.
    const std::string text = dir.file("text.nrrd");
    writeText(text, kNrrdHead + sizes + "encoding: text\n\n1 2 3\n");
    EXPECT_EQ(
        errorMessage([&] { readNrrd(text, ""); }),
        "VolumeSource: '" + text + "': line 8: the file ends after 3 of 1000000000000000 values");
    // Detached raw data.
    writeText(dir.file("data.raw"), "0123456789");
    const std::string detached = dir.file("detached.nhdr");
    writeText(detached, kNrrdHead + sizes + "encoding: raw\ndata file: data.raw\n");
    EXPECT_EQ(errorMessage([&] { readNrrd(detached, ""); }),
              "VolumeSource: '" + detached +
                  "': the raw data holds 10 bytes, expected 4000000000000000 (the file is "
                  "truncated)");
#ifdef STRATA_HAVE_ZLIB
    // Gzip: deflate grows data at most 1032 times.
    const std::string gz = dir.file("gz.nrrd");
    writeText(gz, kNrrdHead + sizes + "encoding: gzip\n\n" + std::string(40, 'x'));
    EXPECT_EQ(errorMessage([&] { readNrrd(gz, ""); }),
              "VolumeSource: '" + gz +
                  "': header claims 100000 x 100000 x 100000 values x 4 bytes = 4e15 bytes, "
                  "more than 1032 times the 40 bytes of gzip data (deflate's largest ratio)");
#endif
}

#ifdef STRATA_HAVE_ZLIB
std::string gzipped(const std::string& data) {
    z_stream z{};
    EXPECT_EQ(deflateInit2(&z, 9, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY), Z_OK);
    std::string out(deflateBound(&z, static_cast<uLong>(data.size())) + 32, '\0');
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
    z.avail_in = static_cast<uInt>(data.size());
    z.next_out = reinterpret_cast<Bytef*>(out.data());
    z.avail_out = static_cast<uInt>(out.size());
    EXPECT_EQ(deflate(&z, Z_FINISH), Z_STREAM_END);
    out.resize(z.total_out);
    deflateEnd(&z);
    return out;
}
#endif

// Claims the file backs but the allocation limit forbids: 16^3 int8 values become 16 KiB of
// float32, more than a limit of 8 KiB (the 4 KiB of data themselves pass).
TEST(HostileNrrd, AllocationLimit) {
    TempDir dir;
    ScopedEnv env("STRATA_MAX_ALLOCATION", "8K");
    const std::string head =
        "NRRD0004\ntype: int8\ndimension: 3\nsizes: 16 16 16\nendian: little\n";
    const std::string limit =
        "more than the allocation limit of 8.0 KiB; set STRATA_MAX_ALLOCATION to raise it";
    const std::string raw = dir.file("raw.nrrd");
    writeText(raw, head + "encoding: raw\n\n" + std::string(4096, '\1'));
    EXPECT_EQ(errorMessage([&] { readNrrd(raw, ""); }),
              "VolumeSource: '" + raw +
                  "': header claims 16 x 16 x 16 values x 4 bytes = 16384 bytes, " + limit);
#ifdef STRATA_HAVE_ZLIB
    const std::string gz = dir.file("gz.nrrd");
    writeText(gz,
              "NRRD0004\ntype: float\ndimension: 3\nsizes: 16 16 16\nendian: little\n"
              "encoding: gzip\n\n" +
                  gzipped(std::string(16384, '\0')));
    EXPECT_EQ(errorMessage([&] { readNrrd(gz, ""); }),
              "VolumeSource: '" + gz +
                  "': header claims 16 x 16 x 16 values x 4 bytes = 16384 bytes, " + limit);
#endif
    // A file larger than the limit is not read at all.
    const std::string big = dir.file("big.nrrd");
    writeText(big, head + "encoding: raw\n\n" + std::string(10000, '\1'));
    EXPECT_EQ(errorMessage([&] { readNrrd(big, ""); }),
              "VolumeSource: '" + big + "': the file holds 9.8 KiB, " + limit);
}

TEST(HostileNrrd, DataFileMustBeARegularFile) {
    TempDir dir;
    const std::string head = kNrrdHead + "sizes: 3 2 4\nendian: little\nencoding: raw\n";
    // A FIFO nobody writes to: opening it would block forever.
    const std::string fifo = dir.file("data.fifo");
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    const std::string fifoHeader = dir.file("fifo.nhdr");
    writeText(fifoHeader, head + "data file: data.fifo\n");
    EXPECT_EQ(errorWithin([&] { readNrrd(fifoHeader, ""); }, fifo),
              "VolumeSource: '" + fifoHeader + "': line 7: the data file '" + fifo +
                  "' is not a regular file (a FIFO)");
    // /dev/zero never ends.
    const std::string zero = dir.file("zero.nhdr");
    writeText(zero, head + "data file: /dev/zero\n");
    EXPECT_EQ(errorWithin([&] { readNrrd(zero, ""); }),
              "VolumeSource: '" + zero +
                  "': line 7: the data file '/dev/zero' is not a regular file (a character "
                  "device)");
    // A folder used to fail deep in the standard library ("basic_filebuf::underflow ...").
    std::filesystem::create_directory(dir.file("folder"));
    const std::string folder = dir.file("folder.nhdr");
    writeText(folder, head + "data file: folder\n");
    EXPECT_EQ(errorMessage([&] { readNrrd(folder, ""); }),
              "VolumeSource: '" + folder + "': line 7: the data file '" + dir.file("folder") +
                  "' is not a regular file (a directory)");
    // The header itself, read directly, gets the same checks.
    EXPECT_EQ(errorWithin([&] { readNrrd(fifo, ""); }, fifo),
              "VolumeSource: '" + fifo + "': not a regular file (a FIFO)");
}

// ---------------------------------------------------------------------------------------------
// MetaImage

std::string metaHeader(const std::string& dims, const std::string& type,
                       const std::string& dataFile, const std::string& extra = "") {
    return "ObjectType = Image\nNDims = 3\nDimSize = " + dims + "\nElementType = " + type + "\n" +
           extra + "ElementDataFile = " + dataFile + "\n";
}

// UBSan found the signed multiply of DimSize overflowing (metaimage_header.cpp).
TEST(HostileMetaImage, OverflowingAndHugeSizes) {
    TempDir dir;
    const std::string overflow = dir.file("overflow.mha");
    writeText(overflow,
              metaHeader("2147483647 2147483647 2147483647", "MET_DOUBLE", "LOCAL") + "xxxx");
    EXPECT_EQ(readError(overflow),
              "VolumeSource: '" + overflow +
                  "': cannot read: header claims 2147483647 x 2147483647 x 2147483647 voxels x 8 "
                  "bytes, which overflows 64 bits");

    ScopedEnv env("STRATA_MAX_ALLOCATION", "1G");
    const std::string huge = dir.file("huge.mhd");
    writeText(dir.file("huge.raw"), "xxxx");
    writeText(huge, metaHeader("100000 100000 100000", "MET_FLOAT", "huge.raw"));
    EXPECT_EQ(readError(huge),
              "VolumeSource: '" + huge +
                  "': cannot read: header claims 100000 x 100000 x 100000 voxels x 4 bytes = "
                  "4e15 bytes, more than the allocation limit of 1.0 GiB; set "
                  "STRATA_MAX_ALLOCATION to raise it");
    // Under the limit but beyond the file.
    const std::string longer = dir.file("longer.mha");
    writeText(longer, metaHeader("100 100 100", "MET_FLOAT", "LOCAL") + "xxxx");
    EXPECT_EQ(readError(longer), "VolumeSource: '" + longer +
                                     "': cannot read: expected 4000000 bytes of voxel data, "
                                     "found 4: the file ends early");
    // Compressed: at most 1032 times the compressed bytes.
    const std::string zipped = dir.file("zipped.mha");
    writeText(zipped, metaHeader("100 100 100", "MET_FLOAT", "LOCAL", "CompressedData = True\n") +
                          std::string(100, 'z'));
    EXPECT_EQ(readError(zipped),
              "VolumeSource: '" + zipped +
                  "': cannot read: header claims 100 x 100 x 100 voxels x 4 bytes = 4e6 bytes, "
                  "more than 1032 times the 100 bytes of compressed voxel data (deflate's "
                  "largest ratio)");
    // Text voxels: a character each at least.
    const std::string text = dir.file("text.mha");
    writeText(text,
              metaHeader("100 100 100", "MET_FLOAT", "LOCAL", "BinaryData = False\n") + "1 2 3\n");
    EXPECT_EQ(readError(text),
              "VolumeSource: '" + text +
                  "': cannot read: header claims 1000000 values as text, but the data holds "
                  "only 6 bytes (each value needs at least one)");
}

TEST(HostileMetaImage, DataFileMustBeARegularFile) {
    TempDir dir;
    const std::string fifo = dir.file("voxels.fifo");
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    const std::string fifoHeader = dir.file("fifo.mhd");
    writeText(fifoHeader, metaHeader("4 3 2", "MET_FLOAT", "voxels.fifo"));
    EXPECT_EQ(errorWithin([&] { readVolume(fifoHeader, ""); }, fifo),
              "VolumeSource: '" + fifoHeader +
                  "': cannot read: data file 'voxels.fifo' (ElementDataFile) is not a regular "
                  "file (a FIFO)");
    const std::string zero = dir.file("zero.mhd");
    writeText(zero, metaHeader("4 3 2", "MET_FLOAT", "/dev/zero"));
    EXPECT_EQ(errorWithin([&] { readVolume(zero, ""); }),
              "VolumeSource: '" + zero +
                  "': cannot read: data file '/dev/zero' (ElementDataFile) is not a regular file "
                  "(a character device)");
    // Text data is checked too (it used to be handed to metaio unchecked).
    const std::string zeroText = dir.file("zero_text.mhd");
    writeText(zeroText, metaHeader("4 3 2", "MET_FLOAT", "/dev/zero", "BinaryData = False\n"));
    EXPECT_EQ(errorWithin([&] { readVolume(zeroText, ""); }),
              "VolumeSource: '" + zeroText +
                  "': cannot read: data file '/dev/zero' (ElementDataFile) is not a regular file "
                  "(a character device)");
    std::filesystem::create_directory(dir.file("folder"));
    const std::string folder = dir.file("folder.mhd");
    writeText(folder, metaHeader("4 3 2", "MET_FLOAT", "folder"));
    EXPECT_EQ(readError(folder),
              "VolumeSource: '" + folder +
                  "': cannot read: data file 'folder' (ElementDataFile) is not a regular file (a "
                  "directory)");
    const std::string list = dir.file("list.mhd");
    writeText(list, metaHeader("4 3 2", "MET_FLOAT", "LIST") + "a.raw\nb.raw\n");
    EXPECT_EQ(readError(list), "VolumeSource: '" + list +
                                   "': cannot read: data split over several files "
                                   "(ElementDataFile = LIST) is not supported");
}

// ---------------------------------------------------------------------------------------------
// Gaussian cube and OpenDX

std::string cubeHead(const std::string& counts, const std::string& perPoint = "") {
    std::istringstream in(counts);
    std::string n1, n2, n3;
    in >> n1 >> n2 >> n3;
    return " comment\n comment\n1 0.0 0.0 0.0" + perPoint + "\n" + n1 + " 0.5 0 0\n" + n2 +
           " 0 0.5 0\n" + n3 + " 0 0 0.5\n6 6.0 0.0 0.0 0.0\n";
}

TEST(HostileCube, HugeGridAndValuesPerPoint) {
    TempDir dir;
    // 10^9 points: the values vector alone would be 4 GB.
    const std::string grid = dir.file("grid.cube");
    writeText(grid, cubeHead("1000 1000 1000") + "1 2 3\n");
    EXPECT_EQ(readError(grid),
              "VolumeSource: '" + grid + "': line 8: the file ends after 3 of 1000000000 values");
    // Nearly 10^15 values per point once made as many field names.
    const std::string perPoint = dir.file("per_point.cube");
    writeText(perPoint, cubeHead("1 1 1", " 999999999999999") + "1 2 3\n");
    EXPECT_EQ(readError(perPoint),
              "VolumeSource: '" + perPoint +
                  "': line 8: the file ends after 3 of 999999999999999 values");
    const std::string overflow = dir.file("overflow.cube");
    writeText(overflow, cubeHead("1024 1024 1024", " 999999999999999") + "1 2 3\n");
    EXPECT_EQ(readError(overflow),
              "VolumeSource: '" + overflow +
                  "': line 4: header claims 1024 x 1024 x 1024 points x 999999999999999 "
                  "values per point, which overflows 64 bits");
}

TEST(HostileCube, AllocationLimit) {
    TempDir dir;
    std::string values;
    for (int i = 0; i < 16 * 16 * 16; ++i) {
        values += i % 16 == 15 ? "0\n" : "0 ";
    }
    const std::string path = dir.file("limit.cube");
    writeText(path, cubeHead("16 16 16") + values);
    ScopedEnv env("STRATA_MAX_ALLOCATION", "12K");
    EXPECT_EQ(readError(path), "VolumeSource: '" + path +
                                   "': header claims 16 x 16 x 16 points x 4 bytes = 16384 bytes, "
                                   "more than the allocation limit of 12.0 KiB; set "
                                   "STRATA_MAX_ALLOCATION to raise it");
}

std::string dxHead(const std::string& counts, const std::string& items) {
    return "object 1 class gridpositions counts " + counts +
           "\norigin 0 0 0\ndelta 1 0 0\ndelta 0 1 0\ndelta 0 0 1\n"
           "object 2 class gridconnections counts " +
           counts + "\nobject 3 class array type double rank 0 items " + items + " data follows\n";
}

TEST(HostileOpenDx, HugeGridAndAllocationLimit) {
    TempDir dir;
    const std::string huge = dir.file("huge.dx");
    writeText(huge, dxHead("1000 1000 1000", "1000000000") + "1 2 3\n");
    EXPECT_EQ(readError(huge),
              "VolumeSource: '" + huge + "': line 8: the file ends after 3 of 1000000000 values");
    std::string values;
    for (int i = 0; i < 16 * 16 * 16; ++i) {
        values += i % 16 == 15 ? "0\n" : "0 ";
    }
    const std::string path = dir.file("limit.dx");
    writeText(path, dxHead("16 16 16", "4096") + values);
    ScopedEnv env("STRATA_MAX_ALLOCATION", "12K");
    EXPECT_EQ(readError(path), "VolumeSource: '" + path +
                                   "': header claims 4096 items x 4 bytes = 16384 bytes, more "
                                   "than the allocation limit of 12.0 KiB; set "
                                   "STRATA_MAX_ALLOCATION to raise it");
}

// Found by the fuzzer: VTK's metaio inflates a corrupt zlib stream forever.
TEST(HostileMetaImage, CorruptCompressedStream) {
    TempDir dir;
    const std::string path = dir.file("corrupt.mha");
    // A zlib header (78 9c) followed by bytes that are no deflate stream.
    writeText(path, metaHeader("2 2 2", "MET_UCHAR", "LOCAL", "CompressedData = True\n") +
                        std::string("\x78\x9c\xff\xff\xff\xff\x00\x00", 8));
    const std::string message = readError(path);
    EXPECT_EQ(message.rfind("VolumeSource: '" + path + "': ", 0), 0u) << message;
    EXPECT_TRUE(contains(message, "the compressed voxel data is corrupt or cut short")) << message;
}

// ---------------------------------------------------------------------------------------------
// VTK XML

const std::string kLimit1G =
    "more than the allocation limit of 1.0 GiB; set STRATA_MAX_ALLOCATION to raise it";

// A 4 x 3 x 2 grid of floats 0..23.
vtkSmartPointer<vtkImageData> smallGrid() {
    auto image = vtkSmartPointer<vtkImageData>::New();
    image->SetDimensions(4, 3, 2);
    vtkNew<vtkFloatArray> scalars;
    scalars->SetName("scalars");
    scalars->SetNumberOfTuples(24);
    for (int i = 0; i < 24; ++i) {
        scalars->SetValue(i, static_cast<float>(i));
    }
    image->GetPointData()->SetScalars(scalars);
    return image;
}

TEST(HostileVtkXml, HugeImageData) {
    TempDir dir;
    ScopedEnv env("STRATA_MAX_ALLOCATION", "1G");
    const std::string huge = dir.file("huge.vti");
    writeText(huge,
              "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" "
              "byte_order=\"LittleEndian\">\n<ImageData WholeExtent=\"0 99999 0 99999 0 99999\" "
              "Origin=\"0 0 0\" Spacing=\"1 1 1\">\n<Piece Extent=\"0 99999 0 99999 0 99999\">\n"
              "<PointData Scalars=\"scalars\">\n<DataArray type=\"Float32\" Name=\"scalars\" "
              "format=\"ascii\">1 2 3</DataArray>\n</PointData>\n</Piece>\n</ImageData>\n"
              "</VTKFile>\n");
    EXPECT_EQ(readError(huge), "VolumeSource: '" + huge +
                                   "': cannot read: PointData array 'scalars': header claims "
                                   "100000 x 100000 x 100000 points x 4 bytes = 4e15 bytes, " +
                                   kLimit1G);

    // Under the limit, but more than a compressed file of this size can hold.
    const std::string real = dir.file("real.vti");
    vtkNew<vtkXMLImageDataWriter> writer;
    writer->SetInputData(smallGrid());
    writer->SetFileName(real.c_str());
    ASSERT_EQ(writer->Write(), 1);
    std::string text = readFile(real);
    for (const std::string from : {"WholeExtent=\"0 3 0 2 0 1\"", "Extent=\"0 3 0 2 0 1\""}) {
        const auto at = text.find(from);
        ASSERT_NE(at, std::string::npos) << from;
        text.replace(at, from.size(), from.substr(0, from.find('"') + 1) + "0 999 0 999 0 99\"");
    }
    const std::string edited = dir.file("edited.vti");
    writeText(edited, text);
    const std::string message = readError(edited);
    expectParts(message, {"VolumeSource: '" + edited +
                              "': cannot read: PointData array "
                              "'scalars': header claims 1000 x 1000 x "
                              "100 points x 4 bytes = 4e8 bytes, the "
                              "file holds only ",
                          "bytes of compressed data"});
}

TEST(HostileVtkXml, HugePolyData) {
    TempDir dir;
    ScopedEnv env("STRATA_MAX_ALLOCATION", "1G");
    const std::string huge = dir.file("huge.vtp");
    writeText(huge,
              "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" "
              "byte_order=\"LittleEndian\">\n<PolyData>\n<Piece NumberOfPoints=\"1000000000000\" "
              "NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" "
              "NumberOfPolys=\"1\">\n<Points>\n<DataArray type=\"Float32\" "
              "NumberOfComponents=\"3\" format=\"ascii\">0 0 0</DataArray>\n</Points>\n"
              "</Piece>\n</PolyData>\n</VTKFile>\n");
    EXPECT_EQ(readError(huge), "MeshSource: '" + huge +
                                   "': cannot read: Points array: header claims 1000000000000 "
                                   "points x 3 components x 4 bytes = 1.2e13 bytes, " +
                                   kLimit1G);
    const std::string cells = dir.file("cells.vtp");
    std::string text = readFile(huge);
    text.replace(text.find("1000000000000"), 13, "3");
    text.replace(text.find("<Points>"), 0,
                 "<CellData><DataArray type=\"Float64\" Name=\"area\" format=\"ascii\">1"
                 "</DataArray></CellData>\n");
    text.replace(text.find("NumberOfPolys=\"1\""), 17, "NumberOfPolys=\"100000000\"");
    writeText(cells, text);
    EXPECT_EQ(readError(cells), "MeshSource: '" + cells +
                                    "': cannot read: CellData array 'area': header claims "
                                    "100000000 cells = 1e8 values, the file holds only " +
                                    std::to_string(text.size()) + " bytes");
}

struct XmlMode {
    int dataMode;    // vtkXMLWriter::Ascii, Binary, Appended
    int compressor;  // vtkXMLWriter::NONE, ZLIB, LZ4, LZMA
    bool header64;
    bool bigEndian;
    bool base64Appended;
};

void writeVtiMode(const std::string& path, const XmlMode& m, int blockSize = 32) {
    vtkNew<vtkXMLImageDataWriter> writer;
    writer->SetInputData(smallGrid());
    writer->SetFileName(path.c_str());
    writer->SetDataMode(m.dataMode);
    writer->SetCompressorType(m.compressor);
    writer->SetBlockSize(blockSize);  // 96 bytes of data: several blocks, a partial last one
    if (m.header64) {
        writer->SetHeaderTypeToUInt64();
    } else {
        writer->SetHeaderTypeToUInt32();
    }
    if (m.bigEndian) {
        writer->SetByteOrderToBigEndian();
    } else {
        writer->SetByteOrderToLittleEndian();
    }
    writer->SetEncodeAppendedData(m.base64Appended);
    ASSERT_EQ(writer->Write(), 1);
}

// The block-header check must not refuse any file VTK writes: every data mode, compressor,
// header word size, byte order and appended encoding, with several blocks per array.
TEST(HostileVtkXml, EveryWriterModeReadsBack) {
    TempDir dir;
    int cases = 0;
    for (int mode : {vtkXMLWriter::Ascii, vtkXMLWriter::Binary, vtkXMLWriter::Appended}) {
        for (int compressor :
             {vtkXMLWriter::NONE, vtkXMLWriter::ZLIB, vtkXMLWriter::LZ4, vtkXMLWriter::LZMA}) {
            for (bool header64 : {false, true}) {
                for (bool bigEndian : {false, true}) {
                    for (bool base64 : {false, true}) {
                        if (base64 && mode != vtkXMLWriter::Appended) {
                            continue;
                        }
                        const XmlMode m{mode, compressor, header64, bigEndian, base64};
                        const std::string path =
                            dir.file("mode" + std::to_string(cases++) + ".vti");
                        writeVtiMode(path, m);
                        const auto volume = readVolume(path, "");
                        ASSERT_EQ(volume->dimensions, glm::ivec3(4, 3, 2)) << path;
                        EXPECT_EQ(volume->value(3, 2, 1), 23.0f) << path;
                        EXPECT_EQ(volume->value(1, 1, 0), 5.0f) << path;
                    }
                }
            }
        }
    }
    EXPECT_EQ(cases, 64);
}

// Replaces the header word `index` (UInt32, little-endian) of the first appended array.
std::string withHeaderWord(std::string text, int index, std::uint32_t value) {
    const auto data = text.find('_', text.find("<AppendedData")) + 1;
    std::memcpy(text.data() + data + 4 * index, &value, 4);
    return text;
}

// VTK allocates the compression header's block table and each block's buffers from the words
// in front of the data before it reads anything else (fuzz/regressions/vti, vtp): they must
// fit in the file and under the allocation limit first.
TEST(HostileVtkXml, CompressionHeaders) {
    TempDir dir;
    ScopedEnv env("STRATA_MAX_ALLOCATION", "1G");
    const std::string real = dir.file("real.vti");
    // 96 bytes in blocks of 32: [3, 32, 0, c1, c2, c3].
    writeVtiMode(real, {vtkXMLWriter::Appended, vtkXMLWriter::ZLIB, false, false, false});
    const std::string text = readFile(real);
    const auto after = [&](const std::string& edited) {
        const auto data = edited.find('_', edited.find("<AppendedData")) + 1;
        return std::to_string(edited.size() - data - 12);
    };
    const std::string prefix = "cannot read: PointData array 'scalars': ";
    auto check = [&](const std::string& name, const std::string& edited,
                     const std::string& expected) {
        const std::string path = dir.file(name);
        writeText(path, edited);
        EXPECT_EQ(readError(path), "VolumeSource: '" + path + "': " + prefix + expected);
    };
    std::string e = withHeaderWord(text, 0, 0x40000000u);
    check("blocks.vti", e,
          "its compression header claims 1073741824 blocks, the file holds only " + after(e) +
              " bytes after it");
    check("last.vti", withHeaderWord(text, 2, 33),
          "its last block (33 bytes) is larger than a block (32)");
    e = withHeaderWord(withHeaderWord(text, 1, 0xF0000000u), 2, 0);
    check("block_size.vti", e,
          "its compression header claims 4026531840 bytes per block = 4.03e9 bytes, " + kLimit1G);
    e = withHeaderWord(text, 3, 0x10000000u);
    check("sizes.vti", e,
          "its compressed blocks add up to more than the " +
              std::to_string(std::stoull(after(e)) - 12) + " bytes the file holds after them");
    e = withHeaderWord(withHeaderWord(text, 1, 40000), 2, 0);
    check("ratio.vti", withHeaderWord(e, 3, 1),
          "block 1 claims 40000 bytes inflated from 1 (at most 1032 times as many)");

    // Uncompressed: one word, the byte count.
    const std::string rawPath = dir.file("raw.vti");
    writeVtiMode(rawPath, {vtkXMLWriter::Appended, vtkXMLWriter::NONE, false, false, false});
    const std::string raw = readFile(rawPath);
    e = withHeaderWord(raw, 0, 0x7FFFFFFFu);
    const auto rawData = e.find('_', e.find("<AppendedData")) + 1;
    check("raw_size.vti", e,
          "its header claims 2147483647 bytes, the file holds only " +
              std::to_string(e.size() - rawData - 4) + " bytes after it");
    std::string offset = raw;
    offset.replace(offset.find("offset=\"0\""), 10, "offset=\"99999\"");
    check("offset.vti", offset,
          "offset=\"99999\" is past the end of the file (" +
              std::to_string(offset.size() - (offset.find('_', offset.find("<AppendedData")) + 1)) +
              " bytes of appended data)");

    // Cut inside the headers themselves.
    const auto cutAfter = [](const std::string& t, std::size_t bytes) {
        return t.substr(0, t.find('_', t.find("<AppendedData")) + 1 + bytes);
    };
    check("cut_size.vti", cutAfter(raw, 2), "the file ends inside its size header");
    check("cut_compression.vti", cutAfter(text, 6), "the file ends inside its compression header");
}

// The header holds no connectivity size: VTK takes it from the last offset, which can claim
// anything. The read must still end in an Error.
TEST(HostileVtkXml, OffsetsClaimingAHugeConnectivity) {
    TempDir dir;
    const std::string path = dir.file("offsets.vtp");
    writeText(path,
              "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" "
              "byte_order=\"LittleEndian\">\n<PolyData>\n<Piece NumberOfPoints=\"3\" "
              "NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" "
              "NumberOfPolys=\"1\">\n<Points>\n<DataArray type=\"Float32\" "
              "NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0 0 1 0</DataArray>\n"
              "</Points>\n<Polys>\n<DataArray type=\"Int64\" Name=\"connectivity\" "
              "format=\"ascii\">0 1 2</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" "
              "format=\"ascii\">1099511627776</DataArray>\n</Polys>\n</Piece>\n</PolyData>\n"
              "</VTKFile>\n");
    ::testing::internal::CaptureStderr();
    const std::string message = readError(path);
    ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(message.rfind("MeshSource: '" + path + "': ", 0), 0u) << message;
}

// ---------------------------------------------------------------------------------------------
// Legacy VTK

const std::string kLegacyPolyHead =
    "# vtk DataFile Version 3.0\nhostile\nASCII\nDATASET POLYDATA\n";

TEST(HostileLegacyVtk, HugeClaims) {
    TempDir dir;
    const std::string binary = dir.file("points_mesh.vtk");
    writeText(binary,
              "# vtk DataFile Version 3.0\nhostile\nBINARY\nDATASET POLYDATA\n"
              "POINTS 1000000000000 float\n" +
                  std::string(36, '\0'));
    EXPECT_EQ(readError(binary),
              "MeshSource: '" + binary +
                  "': cannot read: expected 1000000000000 points (3 components each, "
                  "12000000000000 bytes), the file ends early (36 bytes left)");
    const std::string ascii = dir.file("ascii_mesh.vtk");
    writeText(ascii, kLegacyPolyHead + "POINTS 1000000000000 float\n0 0 0\n1 0 0\n0 1 0\n");
    EXPECT_EQ(readError(ascii), "MeshSource: '" + ascii +
                                    "': cannot read: expected 1000000000000 points (3 components "
                                    "each), the file ends early (19 bytes left)");
    const std::string polygons = dir.file("polygons_mesh.vtk");
    writeText(polygons, kLegacyPolyHead +
                            "POINTS 3 float\n0 0 0\n1 0 0\n0 1 0\nPOLYGONS 1 1000000000000\n"
                            "3 0 1 2\n");
    EXPECT_EQ(readError(polygons),
              "MeshSource: '" + polygons +
                  "': cannot read: expected 1000000000000 values of POLYGONS, the file ends "
                  "early (9 bytes left)");
    const std::string volume = dir.file("volume.vtk");
    writeText(volume,
              "# vtk DataFile Version 3.0\nhostile\nBINARY\nDATASET STRUCTURED_POINTS\n"
              "DIMENSIONS 100000 100000 100000\nSPACING 1 1 1\nORIGIN 0 0 0\n"
              "POINT_DATA 1000000000000000\nSCALARS density float 1\nLOOKUP_TABLE default\n"
              "xxxx");
    EXPECT_EQ(readError(volume),
              "VolumeSource: '" + volume +
                  "': cannot read: expected 1000000000000000 values of 'density' "
                  "(4000000000000000 bytes), the file ends early (4 bytes left)");
    const std::string overflow = dir.file("overflow.vtk");
    writeText(overflow,
              "# vtk DataFile Version 3.0\nhostile\nBINARY\nDATASET STRUCTURED_POINTS\n"
              "DIMENSIONS 2147483647 2147483647 2147483647\nPOINT_DATA 1\n");
    EXPECT_EQ(readError(overflow),
              "VolumeSource: '" + overflow +
                  "': cannot read: DIMENSIONS: header claims 2147483647 x 2147483647 x "
                  "2147483647 points, which overflows 64 bits");
}

TEST(HostileLegacyVtk, AllocationLimit) {
    TempDir dir;
    std::string points;
    for (int i = 0; i < 1000; ++i) {
        points += "0 0 0\n";
    }
    const std::string path = dir.file("limit_mesh.vtk");
    writeText(path, kLegacyPolyHead + "POINTS 1000 float\n" + points);
    ScopedEnv env("STRATA_MAX_ALLOCATION", "10000");
    EXPECT_EQ(readError(path), "MeshSource: '" + path +
                                   "': cannot read: POINTS: header claims 1000 points x 3 "
                                   "components x 4 bytes = 12000 bytes, more than the allocation "
                                   "limit of 9.8 KiB; set STRATA_MAX_ALLOCATION to raise it");
}

TEST(HostileLegacyVtk, CountsThatDoNotMatch) {
    TempDir dir;
    const std::string points = "POINTS 3 float\n0 0 0\n1 0 0\n0 1 0\n";
    const std::vector<std::pair<std::string, std::string>> cases = {
        {points + "POLYGONS 1 4\n3 0 1 7\n", "POLYGONS: a cell refers to point 7 of 3"},
        {points + "POLYGONS 1 4\n9 0 1 2\n",
         "POLYGONS: cell 1 runs past the end of the 4 values the section holds"},
        {points + "POLYGONS 2 4\n3 0 1 2\n",
         "POLYGONS: header claims 2 cells, its 4 values hold 1"},
        {points + "POLYGONS 1 4\n3 0 1 2\nPOINT_DATA 5\n",
         "POINT_DATA 5 does not match the 3 points of the data set"},
        {points + "POLYGONS 1 4\n3 0 1 2\nCELL_DATA 2\n",
         "CELL_DATA 2 does not match the 1 cells of the data set"},
        {points + "POLYGONS 1 4\n3 0 1 2\nPOINT_DATA 3\nFIELD FieldData 1\nheat 1 2 float\n1 2\n",
         "FIELD array 'heat' has 2 tuples, POINT_DATA has 3"},
    };
    for (std::size_t i = 0; i < cases.size(); ++i) {
        const std::string path = dir.file("case" + std::to_string(i) + "_mesh.vtk");
        writeText(path, kLegacyPolyHead + cases[i].first);
        EXPECT_EQ(readError(path), "MeshSource: '" + path + "': cannot read: " + cases[i].second);
    }
    const std::string grid = dir.file("grid_mesh.vtk");
    writeText(grid, "# vtk DataFile Version 3.0\nhostile\nASCII\nDATASET UNSTRUCTURED_GRID\n" +
                        points + "CELLS 1 4\n3 0 1 2\nCELL_TYPES 1\n12\n");
    EXPECT_EQ(readError(grid), "MeshSource: '" + grid +
                                   "': cannot read: CELLS: cell 1 (type 12) has 3 points, "
                                   "expected 8");
    const std::string rectilinear = dir.file("rectilinear_mesh.vtk");
    writeText(rectilinear,
              "# vtk DataFile Version 3.0\nhostile\nASCII\nDATASET RECTILINEAR_GRID\n"
              "DIMENSIONS 2 2 2\nX_COORDINATES 2 float\n0 1\nY_COORDINATES 2 float\n0 1\n");
    EXPECT_EQ(readError(rectilinear), "MeshSource: '" + rectilinear +
                                          "': cannot read: the RECTILINEAR_GRID has no "
                                          "Z_COORDINATES");
}

vtkSmartPointer<vtkPolyData> makeBox() {
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    vtkNew<vtkPoints> points;
    for (int n = 0; n < 8; ++n) {
        points->InsertNextPoint(n & 1, (n & 2) ? 2 : 0, (n & 4) ? 3 : 0);
    }
    poly->SetPoints(points);
    vtkNew<vtkCellArray> quads;
    const vtkIdType faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                   {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : faces) {
        quads->InsertNextCell(4, q);
    }
    poly->SetPolys(quads);
    vtkNew<vtkFloatArray> t;
    t->SetName("temperature");
    for (int n = 0; n < 8; ++n) {
        t->InsertNextValue(static_cast<float>(n));
    }
    poly->GetPointData()->AddArray(t);
    return poly;
}

void writeLegacyPoly(const std::string& path, bool binary) {
    vtkNew<vtkPolyDataWriter> writer;
    writer->SetInputData(makeBox());
    writer->SetFileName(path.c_str());
    if (binary) {
        writer->SetFileTypeToBinary();
    } else {
        writer->SetFileTypeToASCII();
    }
    ASSERT_EQ(writer->Write(), 1);
}

// The same box in the 4.x cell layout ("POLYGONS cells size", each cell its count then ids),
// which VTK 9.1 still reads.
const std::string kBoxVersion4 =
    "# vtk DataFile Version 4.2\nbox\nASCII\nDATASET POLYDATA\nPOINTS 8 float\n"
    "0 0 0 1 0 0 0 2 0 1 2 0 0 0 3 1 0 3 0 2 3 1 2 3\n"
    "POLYGONS 6 30\n4 0 2 3 1\n4 4 5 7 6\n4 0 1 5 4\n4 2 6 7 3\n4 0 4 6 2\n4 1 3 7 5\n";

// The same box as BINARY: big-endian floats and 32-bit ints.
std::string boxVersion4Binary() {
    std::string out = "# vtk DataFile Version 4.2\nbox\nBINARY\nDATASET POLYDATA\nPOINTS 8 float\n";
    auto bigEndian = [&](std::uint32_t v) {
        for (int i = 3; i >= 0; --i) {
            out += static_cast<char>((v >> (8 * i)) & 0xff);
        }
    };
    for (int n = 0; n < 8; ++n) {
        for (const float x : {float(n & 1), (n & 2) ? 2.0f : 0.0f, (n & 4) ? 3.0f : 0.0f}) {
            std::uint32_t bits;
            std::memcpy(&bits, &x, 4);
            bigEndian(bits);
        }
    }
    out += "\nPOLYGONS 6 30\n";
    const std::uint32_t faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                       {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& face : faces) {
        bigEndian(4);
        for (const std::uint32_t id : face) {
            bigEndian(id);
        }
    }
    return out + "\n";
}

// A legacy polydata file cut inside its POLYGONS block crashed VTK 9.1's reader (the 4.x cell
// layout, ASCII and BINARY, at every cut tried; the 5.x layout is checked as well).
TEST(HostileLegacyVtk, PolyDataCutInsidePolygons) {
    TempDir dir;
    struct Source {
        const char* name;
        std::string bytes;
    };
    std::vector<Source> sources;
    for (bool binary : {true, false}) {
        const std::string path = dir.file(binary ? "binary.vtk" : "ascii.vtk");
        writeLegacyPoly(path, binary);
        sources.push_back({binary ? "binary 5.1" : "ascii 5.1", readFile(path)});
    }
    sources.push_back({"ascii 4.2", kBoxVersion4});
    sources.push_back({"binary 4.2", boxVersion4Binary()});
    ::testing::internal::CaptureStderr();
    for (const auto& source : sources) {
        SCOPED_TRACE(source.name);
        const std::size_t begin = source.bytes.find("POLYGONS");
        ASSERT_NE(begin, std::string::npos);
        std::size_t end = source.bytes.find("POINT_DATA", begin);
        if (end == std::string::npos) {
            end = source.bytes.size();
        }
        // Every tenth of the block after its keyword, and just before its last value ends.
        const std::size_t keyword = std::strlen("POLYGONS ");
        std::vector<std::size_t> cuts;
        for (int tenth = 0; tenth < 10; ++tenth) {
            cuts.push_back(begin + keyword +
                           (end - begin - keyword) * static_cast<std::size_t>(tenth) / 10);
        }
        const bool ascii = source.bytes.find("\nASCII\n") != std::string::npos;
        cuts.push_back(ascii ? source.bytes.find_last_of("0123456789", end - 1) : end - 2);
        for (const std::size_t cut : cuts) {
            SCOPED_TRACE("cut at byte " + std::to_string(cut));
            const std::string path = dir.file("cut_mesh.vtk");
            writeText(path, source.bytes.substr(0, cut));
            const std::string message = readError(path);
            EXPECT_EQ(message.rfind("MeshSource: '" + path + "': cannot read: ", 0), 0u) << message;
            EXPECT_TRUE(contains(message, "POLYGONS")) << message;
        }
    }
    ::testing::internal::GetCapturedStderr();
}

// ---------------------------------------------------------------------------------------------
// PLY, OBJ, PDB

TEST(HostileMesh, HugePly) {
    TempDir dir;
    const std::string path = dir.file("huge.ply");
    writeText(path,
              "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\n"
              "property float x\nproperty float y\nproperty float z\nend_header\n" +
                  std::string(24, '\0'));
    EXPECT_EQ(readError(path),
              "MeshSource: '" + path +
                  "': cannot read: header claims 1000000000000 'vertex' elements x 12 bytes = "
                  "1.2e13 bytes (at least), the file holds 24 bytes after the header");
}

// Shapes the fuzzer found that crashed VTK 9.1's PLY reader (fuzz/regressions/ply/), which
// Strata's own reader (ply_reader.h) replaced: each must still end in a clear error.
TEST(HostileMesh, PlyShapesThatCrashVtk) {
    TempDir dir;
    const std::string header =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
        "property float y\nproperty float z\n";
    const std::string faces = "element face 1\nproperty list uchar int vertex_indices\n";
    const std::string body = "0 0 0\n1 0 0\n0 1 0\n";
    const struct {
        std::string name, text, problem;
    } cases[] = {
        {"no_faces.ply", header + "end_header\n" + body,
         "PLY file has no 'face' element (Strata reads triangle meshes)"},
        {"empty_element.ply",
         header + "element extra 2\n" + faces + "end_header\n" + body + "3 0 1 2\n",
         "PLY element 'extra' has no properties"},
        {"count_junk.ply",
         header + "element face 6ces\nproperty list uchar int vertex_indices\nend_header\n" + body,
         "PLY header: malformed line 'element face 6ces'"},
        {"nul.ply",
         header + faces + "end_header\n0 0 0\n1 0 0\n0 1 " + std::string(1, '\0') + "0\n3 0 1 2\n",
         "'vertex' element 3: 'z' is '\\x000', not a number"},
    };
    for (const auto& c : cases) {
        const std::string path = dir.file(c.name);
        writeText(path, c.text);
        const std::string message = readError(path);
        EXPECT_EQ(message.rfind("MeshSource: '" + path + "': cannot read: ", 0), 0u) << message;
        EXPECT_TRUE(contains(message, c.problem)) << message;
    }
}

TEST(HostileMesh, FilesLargerThanTheLimitAndFifos) {
    TempDir dir;
    const std::string obj = dir.file("big.obj");
    std::string text;
    while (text.size() < 2048) {
        text += "v 0 0 0\n";
    }
    writeText(obj, text + "f 1 2 3\n");
    const std::string pdb = dir.file("big.pdb");
    std::string atoms;
    while (atoms.size() < 2048) {
        atoms +=
            "ATOM      2  CA  HIS A   4       9.940   0.115   8.847  1.00 22.64           C  \n";
    }
    writeText(pdb, atoms);
    {
        ScopedEnv env("STRATA_MAX_ALLOCATION", "1K");
        const std::string limit =
            "more than the allocation limit of 1.0 KiB; set STRATA_MAX_ALLOCATION to raise it";
        EXPECT_EQ(readError(obj),
                  "MeshSource: '" + obj + "': cannot read: the file holds 2.0 KiB, " + limit);
        EXPECT_EQ(readError(pdb),
                  "MoleculeSource: '" + pdb + "': the file holds 2.1 KiB, " + limit);
    }
    for (const char* name : {"pipe.obj", "pipe.pdb", "pipe.vtk", "pipe.nrrd"}) {
        const std::string fifo = dir.file(name);
        ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
        const std::string who = contains(name, "pdb")   ? "MoleculeSource"
                                : contains(name, "obj") ? "MeshSource"
                                                        : "VolumeSource";
        EXPECT_EQ(errorWithin([&] { readAny(fifo); }, fifo),
                  who + ": '" + fifo + "': not a regular file (a FIFO)");
    }
}

// ---------------------------------------------------------------------------------------------
// Every format cut short and with flipped bytes: an Error or a valid result, never a crash.

struct Fixture {
    std::string name;  // file name; the main file of the format
    std::function<void(const TempDir&, const std::string&)> write;
    std::string dataFile;  // detached data, cut and flipped as well (empty: none)
};

std::string rawFloats(int count) {
    std::string out;
    for (int i = 0; i < count; ++i) {
        const float v = 0.5f * static_cast<float>(i) - 3.0f;
        char b[4];
        std::memcpy(b, &v, 4);
        out.append(b, 4);
    }
    return out;
}

vtkSmartPointer<vtkImageData> makeGrid() {
    auto image = vtkSmartPointer<vtkImageData>::New();
    image->SetDimensions(4, 3, 2);
    vtkNew<vtkFloatArray> scalars;
    scalars->SetName("scalars");
    vtkNew<vtkFloatArray> vectors;
    vectors->SetName("vectors");
    vectors->SetNumberOfComponents(3);
    for (int i = 0; i < 24; ++i) {
        scalars->InsertNextValue(static_cast<float>(i));
        vectors->InsertNextTuple3(i, -i, 0.5 * i);
    }
    image->GetPointData()->SetScalars(scalars);
    image->GetPointData()->SetVectors(vectors);
    return image;
}

std::vector<Fixture> fixtures() {
    std::vector<Fixture> all;
    for (bool binary : {true, false}) {
        all.push_back(
            {binary ? "poly_binary_mesh.vtk" : "poly_ascii_mesh.vtk",
             [binary](const TempDir&, const std::string& p) { writeLegacyPoly(p, binary); }, ""});
        all.push_back({binary ? "points_binary.vtk" : "points_ascii.vtk",
                       [binary](const TempDir&, const std::string& p) {
                           vtkNew<vtkStructuredPointsWriter> writer;
                           writer->SetInputData(makeGrid());
                           writer->SetFileName(p.c_str());
                           if (binary) {
                               writer->SetFileTypeToBinary();
                           }
                           writer->Write();
                       },
                       ""});
        all.push_back({binary ? "grid_binary_mesh.vtk" : "grid_ascii_mesh.vtk",
                       [binary](const TempDir&, const std::string& p) {
                           vtkNew<vtkUnstructuredGrid> grid;
                           vtkNew<vtkPoints> points;
                           for (int n = 0; n < 8; ++n) {
                               points->InsertNextPoint(n & 1, (n >> 1) & 1, (n >> 2) & 1);
                           }
                           grid->SetPoints(points);
                           vtkNew<vtkHexahedron> hex;
                           const int order[8] = {0, 1, 3, 2, 4, 5, 7, 6};
                           for (int n = 0; n < 8; ++n) {
                               hex->GetPointIds()->SetId(n, order[n]);
                           }
                           grid->InsertNextCell(hex->GetCellType(), hex->GetPointIds());
                           vtkNew<vtkUnstructuredGridWriter> writer;
                           writer->SetInputData(grid);
                           writer->SetFileName(p.c_str());
                           if (binary) {
                               writer->SetFileTypeToBinary();
                           }
                           writer->Write();
                       },
                       ""});
        all.push_back({binary ? "cells_binary_mesh.vtu" : "cells_ascii_mesh.vtu",
                       [binary](const TempDir&, const std::string& p) {
                           vtkNew<vtkUnstructuredGrid> grid;
                           vtkNew<vtkPoints> points;
                           vtkNew<vtkFloatArray> values;
                           values->SetName("values");
                           for (int n = 0; n < 8; ++n) {
                               points->InsertNextPoint(n & 1, (n >> 1) & 1, (n >> 2) & 1);
                               values->InsertNextValue(float(n));
                           }
                           grid->SetPoints(points);
                           grid->GetPointData()->SetScalars(values);
                           vtkNew<vtkHexahedron> hex;
                           const int order[8] = {0, 1, 3, 2, 4, 5, 7, 6};
                           for (int n = 0; n < 8; ++n) {
                               hex->GetPointIds()->SetId(n, order[n]);
                           }
                           grid->InsertNextCell(hex->GetCellType(), hex->GetPointIds());
                           vtkNew<vtkXMLUnstructuredGridWriter> writer;
                           writer->SetInputData(grid);
                           writer->SetFileName(p.c_str());
                           if (binary) {
                               writer->SetDataModeToBinary();
                           } else {
                               writer->SetDataModeToAscii();
                           }
                           writer->Write();
                       },
                       ""});
        // VolVis SLC (io/slc_reader.h): 4 x 3 x 2 bytes, raw or each slice one run.
        all.push_back({binary ? "slices_raw.slc" : "slices_rle.slc",
                       [binary](const TempDir&, const std::string& p) {
                           std::string bytes = "11111\n4 3 2 8\n1 1 1\n1 6 0\n" +
                                               std::string(binary ? "0" : "1") + "\n2 1 X" +
                                               std::string("\x01\x02\x03\x04\x05\x06", 6);
                           for (int k = 0; k < 2; ++k) {
                               if (binary) {
                                   bytes += std::string(12, char(10 + k));
                               } else {
                                   bytes += "3 X";
                                   bytes += char(12);
                                   bytes += char(10 + k);
                                   bytes += char(0);
                               }
                           }
                           writeText(p, bytes);
                       },
                       ""});
        all.push_back({binary ? "box_binary.ply" : "box_ascii.ply",
                       [binary](const TempDir&, const std::string& p) {
                           vtkNew<vtkPLYWriter> writer;
                           writer->SetInputData(makeBox());
                           writer->SetFileName(p.c_str());
                           if (binary) {
                               writer->SetFileTypeToBinary();
                           } else {
                               writer->SetFileTypeToASCII();
                           }
                           writer->Write();
                       },
                       ""});
        all.push_back({binary ? "box_binary.stl" : "box_ascii.stl",
                       [binary](const TempDir&, const std::string& p) {
                           vtkNew<vtkTriangleFilter> triangles;
                           triangles->SetInputData(makeBox());
                           vtkNew<vtkSTLWriter> writer;
                           writer->SetInputConnection(triangles->GetOutputPort());
                           writer->SetFileName(p.c_str());
                           if (binary) {
                               writer->SetFileTypeToBinary();
                           } else {
                               writer->SetFileTypeToASCII();
                           }
                           writer->Write();
                       },
                       ""});
        all.push_back({binary ? "grid_appended.vti" : "grid_ascii.vti",
                       [binary](const TempDir&, const std::string& p) {
                           vtkNew<vtkXMLImageDataWriter> writer;
                           writer->SetInputData(makeGrid());
                           writer->SetFileName(p.c_str());
                           if (!binary) {
                               writer->SetDataModeToAscii();
                           }
                           writer->Write();
                       },
                       ""});
        all.push_back({binary ? "box_appended.vtp" : "box_ascii.vtp",
                       [binary](const TempDir&, const std::string& p) {
                           vtkNew<vtkXMLPolyDataWriter> writer;
                           writer->SetInputData(makeBox());
                           writer->SetFileName(p.c_str());
                           if (!binary) {
                               writer->SetDataModeToAscii();
                           }
                           writer->Write();
                       },
                       ""});
    }
    all.push_back({"box4_mesh.vtk",
                   [](const TempDir&, const std::string& p) { writeText(p, kBoxVersion4); }, ""});
    all.push_back({"box4_binary_mesh.vtk",
                   [](const TempDir&, const std::string& p) { writeText(p, boxVersion4Binary()); },
                   ""});
    all.push_back({"local.mha",
                   [](const TempDir&, const std::string& p) {
                       writeText(p, metaHeader("4 3 2", "MET_FLOAT", "LOCAL") + rawFloats(24));
                   },
                   ""});
    all.push_back({"detached.mhd",
                   [](const TempDir& dir, const std::string& p) {
                       writeText(p, metaHeader("4 3 2", "MET_FLOAT", "detached.raw"));
                       writeText(dir.file("detached.raw"), rawFloats(24));
                   },
                   "detached.raw"});
    const std::string nrrdHead = kNrrdHead + "sizes: 4 3 2\nspacings: 1 1 1\nendian: little\n";
    all.push_back({"raw.nrrd",
                   [nrrdHead](const TempDir&, const std::string& p) {
                       writeText(p, nrrdHead + "encoding: raw\n\n" + rawFloats(24));
                   },
                   ""});
    all.push_back({"text.nrrd",
                   [nrrdHead](const TempDir&, const std::string& p) {
                       std::string values;
                       for (int i = 0; i < 24; ++i) {
                           values += std::to_string(i) + (i % 4 == 3 ? "\n" : " ");
                       }
                       writeText(p, nrrdHead + "encoding: text\n\n" + values);
                   },
                   ""});
#ifdef STRATA_HAVE_ZLIB
    all.push_back({"gzip.nrrd",
                   [nrrdHead](const TempDir&, const std::string& p) {
                       writeText(p, nrrdHead + "encoding: gzip\n\n" + gzipped(rawFloats(24)));
                   },
                   ""});
#endif
    all.push_back({"detached.nhdr",
                   [nrrdHead](const TempDir& dir, const std::string& p) {
                       writeText(p, nrrdHead + "encoding: raw\ndata file: voxels.raw\n");
                       writeText(dir.file("voxels.raw"), rawFloats(24));
                   },
                   "voxels.raw"});
    all.push_back({"grid.cube",
                   [](const TempDir&, const std::string& p) {
                       std::string values;
                       for (int i = 0; i < 24; ++i) {
                           values += std::to_string(i) + (i % 6 == 5 ? "\n" : " ");
                       }
                       writeText(p, cubeHead("4 3 2") + values);
                   },
                   ""});
    all.push_back({"grid.dx",
                   [](const TempDir&, const std::string& p) {
                       std::string values;
                       for (int i = 0; i < 24; ++i) {
                           values += std::to_string(i) + (i % 3 == 2 ? "\n" : " ");
                       }
                       writeText(p, dxHead("4 3 2", "24") + values +
                                        "attribute \"dep\" string \"positions\"\n");
                   },
                   ""});
    all.push_back({"box.obj",
                   [](const TempDir&, const std::string& p) {
                       writeText(p,
                                 "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nvt 0 0\n"
                                 "f 1/1/1 2/1/1 3/1/1\nf 1//1 3//1 4//1\n");
                   },
                   ""});
    all.push_back({"protein.pdb",
                   [](const TempDir&, const std::string& p) {
                       writeText(p,
                                 "HELIX    1   1 HIS A    4  HIS A    5  1\n"
                                 "ATOM      1  N   HIS A   4      10.940   0.115   8.847  1.00 "
                                 "22.64           N  \n"
                                 "ATOM      2  CA  HIS A   4       9.940   0.115   8.847  1.00 "
                                 "22.64           C  \n"
                                 "HETATM 2041 ZN    ZN A 262      -6.788  -1.621  15.381  1.00  "
                                 "5.54          ZN  \nEND\n");
                   },
                   ""});
    all.push_back({"charges.pqr",
                   [](const TempDir&, const std::string& p) {
                       writeText(p,
                                 "ATOM      1  N   HIS     4      10.940   0.115   8.847 -0.3 1.8\n"
                                 "ATOM      2  CA  HIS     4       9.940   0.115   8.847  0.1 "
                                 "1.9\n");
                   },
                   ""});
    return all;
}

class EveryFormat : public ::testing::TestWithParam<Fixture> {};

// The valid file reads; cut at 10 %, 50 %, 90 % and one byte short, and with bytes flipped all
// over it, it reads or fails with an Error that names it.
TEST_P(EveryFormat, CutAndFlippedFilesFailCleanly) {
    TempDir dir;
    const Fixture& fixture = GetParam();
    const std::string path = dir.file(fixture.name);
    fixture.write(dir, path);
    ScopedLogCapture quiet;
    try {
        readAny(path);
    } catch (const std::exception& e) {
        FAIL() << "the valid file does not read: " << e.what();
    }
    std::vector<std::string> targets = {path};
    if (!fixture.dataFile.empty()) {
        targets.push_back(dir.file(fixture.dataFile));
    }
    for (const std::string& target : targets) {
        const std::string original = readFile(target);
        const std::size_t size = original.size();
        auto expectCleanRead = [&](const std::string& what) {
            SCOPED_TRACE(what);
            try {
                readAny(path);
            } catch (const Error& e) {
                const std::string message = e.what();
                EXPECT_TRUE(contains(message, "'" + path + "'")) << message;
                EXPECT_EQ(message.find('\n'), std::string::npos) << message;
            } catch (const std::exception& e) {
                ADD_FAILURE() << "not a strata::Error: " << e.what();
            }
        };
        for (const std::size_t cut : {size / 10, size / 2, size * 9 / 10, size - 1}) {
            writeText(target, original.substr(0, cut));
            expectCleanRead(target + " cut to " + std::to_string(cut) + " of " +
                            std::to_string(size) + " bytes");
        }
        // One byte at a time flipped at 32 places, then all 32 at once.
        std::string allFlipped = original;
        for (int k = 0; k < 32; ++k) {
            const std::size_t at = (size * static_cast<std::size_t>(k)) / 32;
            std::string flipped = original;
            flipped[at] = static_cast<char>(~flipped[at]);
            allFlipped[at] = static_cast<char>(~allFlipped[at]);
            writeText(target, flipped);
            expectCleanRead(target + " with byte " + std::to_string(at) + " flipped");
        }
        writeText(target, allFlipped);
        expectCleanRead(target + " with 32 bytes flipped");
        writeText(target, original);
    }
}

// Every format in the readers' registries has a fixture above (so it is cut and flipped), and
// fuzz seeds (fuzz/seeds/<target>/ holds a file with one of its extensions): a format added to
// a registry without them fails here, naming it.
TEST(EveryRegisteredFormat, HasAFixtureAndFuzzSeeds) {
    std::vector<std::pair<std::string, std::vector<std::string>>> formats;
    for (const VolumeFormatInfo& f : VolumeFormats::all())
        formats.push_back({"volume format '" + f.name + "'", f.extensions});
    for (const MeshFormatInfo& f : MeshFormats::all())
        formats.push_back({"mesh format '" + f.name + "'", f.extensions});
    std::set<std::string> fixtureExtensions, seedExtensions;
    for (const Fixture& fixture : fixtures())
        fixtureExtensions.insert(lowerExtension(fixture.name));
    for (const auto& entry :
         std::filesystem::recursive_directory_iterator(STRATA_SOURCE_DIR "/fuzz/seeds")) {
        if (entry.is_regular_file())
            seedExtensions.insert(lowerExtension(entry.path().string()));
    }
    EXPECT_GT(formats.size(), 10u);
    for (const auto& [name, extensions] : formats) {
        const auto in = [&](const std::set<std::string>& found) {
            return std::any_of(extensions.begin(), extensions.end(),
                               [&](const std::string& ext) { return found.count(ext) > 0; });
        };
        EXPECT_TRUE(in(fixtureExtensions)) << name << " has no hostile-input fixture";
        EXPECT_TRUE(in(seedExtensions)) << name << " has no fuzz seeds (fuzz/make_seeds.py)";
    }
}

INSTANTIATE_TEST_SUITE_P(Io, EveryFormat, ::testing::ValuesIn(fixtures()), [](const auto& row) {
    std::string name = row.param.name;
    for (char& c : name) {
        if (!std::isalnum(static_cast<unsigned char>(c))) {
            c = '_';
        }
    }
    return name;
});

}  // namespace
}  // namespace strata
