// HDF5 writer: files are read back with the plain HDF5 C API (and h5dump), never with the writer.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "output/detail/hdf5_handles.hpp"
#include "output/h5_writer.hpp"
#include "output/hdf5_errors.hpp"
#include "support/errors.hpp"
#include "support/file_size_limit.hpp"
#include "support/output_files.hpp"
#include "support/scratch_dir.hpp"

namespace cranebench {
namespace {

namespace fs = std::filesystem;
using test_support::Entries;
using test_support::ErrorOf;
using test_support::FileSizeLimit;
using test_support::ReadText;
using test_support::ScratchDir;

// Read-back helpers over the raw C API. ASSERT-style failures throw so that helpers can return.
void Require(bool condition, const std::string& what) {
  if (!condition) throw std::runtime_error("read-back failed: " + what);
}

H5FileId OpenForReading(const fs::path& path) {
  DisableHdf5ErrorPrinting();
  H5FileId file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  Require(file.valid(), "H5Fopen " + path.string() + ": " + TakeHdf5ErrorStack());
  return file;
}

std::vector<hsize_t> Shape(hid_t dataset) {
  H5DataspaceId space(H5Dget_space(dataset));
  Require(space.valid(), "H5Dget_space");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

std::vector<double> ReadDoubles(hid_t dataset) {
  std::size_t count = 1;
  for (hsize_t dim : Shape(dataset)) count *= dim;
  std::vector<double> values(count);
  if (count > 0) {
    Require(H5Dread(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0,
            "H5Dread");
  }
  return values;
}

// Checks the string is stored the way h5py reads as `str`: variable length, UTF-8.
void RequireVariableUtf8(hid_t attribute) {
  H5DatatypeId type(H5Aget_type(attribute));
  Require(H5Tget_class(type.get()) == H5T_STRING, "attribute is not a string");
  Require(H5Tis_variable_str(type.get()) > 0, "string is not variable-length");
  Require(H5Tget_cset(type.get()) == H5T_CSET_UTF8, "string is not UTF-8");
}

H5DatatypeId MemoryStringType() {
  H5DatatypeId type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  return type;
}

std::string ReadStringAttribute(hid_t object, const char* name) {
  H5AttributeId attribute(H5Aopen(object, name, H5P_DEFAULT));
  Require(attribute.valid(), std::string("H5Aopen ") + name);
  RequireVariableUtf8(attribute.get());
  H5DataspaceId space(H5Aget_space(attribute.get()));
  Require(H5Sget_simple_extent_type(space.get()) == H5S_SCALAR, "string attribute not scalar");
  const H5DatatypeId type = MemoryStringType();
  char* value = nullptr;
  Require(H5Aread(attribute.get(), type.get(), &value) >= 0, "H5Aread");
  std::string out = value != nullptr ? value : "";
  H5free_memory(value);
  return out;
}

std::vector<std::string> ReadStringArrayAttribute(hid_t object, const char* name) {
  H5AttributeId attribute(H5Aopen(object, name, H5P_DEFAULT));
  Require(attribute.valid(), std::string("H5Aopen ") + name);
  RequireVariableUtf8(attribute.get());
  H5DataspaceId space(H5Aget_space(attribute.get()));
  Require(H5Sget_simple_extent_ndims(space.get()) == 1, "string array attribute not 1-D");
  const auto count = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get()));
  std::vector<char*> pointers(count + 1, nullptr);  // +1: a valid buffer when empty
  const H5DatatypeId type = MemoryStringType();
  Require(H5Aread(attribute.get(), type.get(), pointers.data()) >= 0, "H5Aread");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < count; ++i) {
    out.emplace_back(pointers[i] != nullptr ? pointers[i] : "");
    H5free_memory(pointers[i]);
  }
  return out;
}

template <typename T>
T ReadScalarAttribute(hid_t object, const char* name, hid_t memory_type, H5T_class_t expected) {
  H5AttributeId attribute(H5Aopen(object, name, H5P_DEFAULT));
  Require(attribute.valid(), std::string("H5Aopen ") + name);
  H5DatatypeId type(H5Aget_type(attribute.get()));
  Require(H5Tget_class(type.get()) == expected, std::string("class of ") + name);
  Require(H5Tget_size(type.get()) == 8, std::string("size of ") + name);
  T value{};
  Require(H5Aread(attribute.get(), memory_type, &value) >= 0, "H5Aread");
  return value;
}

struct Filters {
  std::vector<H5Z_filter_t> ids;
  unsigned deflate_level = 0;
  std::vector<hsize_t> chunk;
};

Filters ReadFilters(hid_t dataset) {
  H5PropertyListId dcpl(H5Dget_create_plist(dataset));
  Require(dcpl.valid(), "H5Dget_create_plist");
  Require(H5Pget_layout(dcpl.get()) == H5D_CHUNKED, "layout is not chunked");
  Filters out;
  const int count = H5Pget_nfilters(dcpl.get());
  for (unsigned i = 0; i < static_cast<unsigned>(count); ++i) {
    unsigned flags = 0;
    unsigned values[4] = {0, 0, 0, 0};
    std::size_t value_count = 4;
    unsigned config = 0;
    const H5Z_filter_t id =
        H5Pget_filter2(dcpl.get(), i, &flags, &value_count, values, 0, nullptr, &config);
    out.ids.push_back(id);
    if (id == H5Z_FILTER_DEFLATE && value_count >= 1) out.deflate_level = values[0];
  }
  out.chunk.resize(4);
  const int rank = H5Pget_chunk(dcpl.get(), 4, out.chunk.data());
  out.chunk.resize(static_cast<std::size_t>(rank));
  return out;
}

// q-like trace: 4 columns of 5000 rows, one chunk of 5000 rows per column.
constexpr std::size_t kRows = 5000;
constexpr std::size_t kCols = 4;

std::vector<double> MakeTrace(std::size_t rows, std::size_t cols, unsigned seed) {
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> values(rows * cols);
  for (double& value : values) value = noise(engine);
  return values;
}

std::vector<double> MakeTime(std::size_t rows) {
  std::vector<double> t(rows);
  for (std::size_t i = 0; i < rows; ++i) t[i] = 1e-3 * static_cast<double>(i);
  return t;
}

const std::vector<std::string> kQColumns = {"x", "l", "delta", "theta"};
const std::string kRunGroup = "/runs/harsh/proposed-asmc";

// A long resolved-scenario JSON: larger than the 64 KiB limit of compact attribute storage.
std::string LongJson() {
  std::string json = "{\"name\": \"harsh\", \"note\": \"σ = ė + λe\", \"samples\": [";
  for (int i = 0; i < 20000; ++i) json += (i ? ", " : "") + std::to_string(i);
  return json + "]}";
}

// The same sequence of calls every time: used for the determinism test.
void WriteExampleFile(const fs::path& path) {
  const std::vector<double> q = MakeTrace(kRows, kCols, 42);
  const std::vector<double> t = MakeTime(kRows);
  H5File file(path);
  file.SetStringAttribute("/", "version", "0.1.0");
  file.WriteVector(kRunGroup, "t", t.data(), t.size(), "s", "t");
  file.WriteMatrix(kRunGroup, "q", q.data(), kRows, kCols, "m, m, rad, rad", kQColumns);
  file.SetStringAttribute(kRunGroup, "status", "ok");
  file.SetStringAttribute(kRunGroup, "scenario_json", LongJson());
  file.SetDoubleAttribute(kRunGroup, "final_K_star", 12.5);
  file.SetInt64Attribute(kRunGroup, "solver_steps", std::int64_t{123456789012});
  file.SetStringArrayAttribute(kRunGroup, "warnings", {"first", "zweite ü"});
  file.Commit();
}

TEST(H5Writer, WritesGroupsDatasetsAndAttributesReadableByTheCApi) {
  ScratchDir dir;
  const fs::path path = dir.path() / "traces.h5";
  WriteExampleFile(path);

  const H5FileId file = OpenForReading(path);
  EXPECT_EQ(ReadStringAttribute(file.get(), "version"), "0.1.0");

  H5GroupId run(H5Gopen2(file.get(), kRunGroup.c_str(), H5P_DEFAULT));
  ASSERT_TRUE(run.valid());
  EXPECT_EQ(ReadStringAttribute(run.get(), "status"), "ok");
  EXPECT_EQ(ReadStringAttribute(run.get(), "scenario_json"), LongJson());
  EXPECT_EQ(ReadScalarAttribute<double>(run.get(), "final_K_star", H5T_NATIVE_DOUBLE, H5T_FLOAT),
            12.5);
  EXPECT_EQ(
      ReadScalarAttribute<std::int64_t>(run.get(), "solver_steps", H5T_NATIVE_INT64, H5T_INTEGER),
      123456789012);
  EXPECT_EQ(ReadStringArrayAttribute(run.get(), "warnings"),
            (std::vector<std::string>{"first", "zweite ü"}));

  H5DatasetId q(H5Dopen2(run.get(), "q", H5P_DEFAULT));
  ASSERT_TRUE(q.valid());
  EXPECT_EQ(Shape(q.get()), (std::vector<hsize_t>{kRows, kCols}));
  EXPECT_EQ(ReadDoubles(q.get()), MakeTrace(kRows, kCols, 42));  // bit-exact: lossless filters
  EXPECT_EQ(ReadStringAttribute(q.get(), "units"), "m, m, rad, rad");
  EXPECT_EQ(ReadStringArrayAttribute(q.get(), "columns"), kQColumns);
  const Filters q_filters = ReadFilters(q.get());
  EXPECT_EQ(q_filters.ids, (std::vector<H5Z_filter_t>{H5Z_FILTER_SHUFFLE, H5Z_FILTER_DEFLATE}));
  EXPECT_EQ(q_filters.deflate_level, 1u);
  EXPECT_EQ(q_filters.chunk, (std::vector<hsize_t>{kRows, 1}));
  {
    H5DatatypeId type(H5Dget_type(q.get()));
    EXPECT_GT(H5Tequal(type.get(), H5T_IEEE_F64LE), 0);
  }

  H5DatasetId t(H5Dopen2(file.get(), (kRunGroup + "/t").c_str(), H5P_DEFAULT));
  ASSERT_TRUE(t.valid());
  EXPECT_EQ(Shape(t.get()), (std::vector<hsize_t>{kRows}));
  EXPECT_EQ(ReadDoubles(t.get()), MakeTime(kRows));
  EXPECT_EQ(ReadStringAttribute(t.get(), "units"), "s");
  EXPECT_EQ(ReadStringArrayAttribute(t.get(), "columns"), std::vector<std::string>{"t"});
  EXPECT_EQ(ReadFilters(t.get()).ids,
            (std::vector<H5Z_filter_t>{H5Z_FILTER_SHUFFLE, H5Z_FILTER_DEFLATE}));
  EXPECT_EQ(ReadFilters(t.get()).chunk, (std::vector<hsize_t>{kRows}));
}

TEST(H5Writer, CommitLeavesOnlyTheFinalFile) {
  ScratchDir dir;
  const fs::path path = dir.path() / "traces.h5";
  fs::path temp;
  {
    H5File file(path);
    temp = file.temp_path();
    EXPECT_EQ(temp.parent_path(), dir.path());
    EXPECT_TRUE(fs::exists(temp));
    EXPECT_FALSE(fs::exists(path));  // nothing under the final name before Commit
    file.CreateGroup("/runs");
    file.Commit();
    EXPECT_TRUE(file.committed());
    EXPECT_TRUE(file.temp_path().empty());
  }
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"traces.h5"});
  EXPECT_GT(H5Fis_hdf5(path.c_str()), 0);
}

TEST(H5Writer, DestroyingWithoutCommitLeavesNothing) {
  ScratchDir dir;
  const fs::path path = dir.path() / "traces.h5";
  const std::vector<double> t = MakeTime(100);
  {
    H5File file(path);
    file.WriteVector("/runs/a/b", "t", t.data(), t.size(), "s", "t");
  }
  EXPECT_TRUE(Entries(dir.path()).empty());
}

TEST(H5Writer, ExceptionUnwindingLeavesNothing) {
  ScratchDir dir;
  const fs::path path = dir.path() / "traces.h5";
  const std::vector<double> t = MakeTime(100);
  EXPECT_THROW(
      {
        H5File file(path);
        file.WriteVector("/runs/a/b", "t", t.data(), t.size(), "s", "t");
        throw std::runtime_error("simulated failure while writing");
      },
      std::runtime_error);
  EXPECT_TRUE(Entries(dir.path()).empty());
}

std::string CreationMessage(const fs::path& path) {
  return ErrorOf<OutputError>([&] { H5File file(path); });
}

TEST(H5Writer, MissingDirectoryIsReportedBeforeAnyWork) {
  ScratchDir dir;
  const fs::path path = dir.path() / "missing" / "traces.h5";
  EXPECT_EQ(CreationMessage(path),
            "cannot create output file '" + path.string() + "': No such file or directory");
  EXPECT_TRUE(Entries(dir.path()).empty());
}

TEST(H5Writer, ParentThatIsARegularFileIsReported) {
  ScratchDir dir;
  std::ofstream(dir.path() / "plain") << "x";
  const fs::path path = dir.path() / "plain" / "traces.h5";
  EXPECT_EQ(CreationMessage(path),
            "cannot create output file '" + path.string() + "': Not a directory");
}

TEST(H5Writer, UnwritableDirectoryIsReported) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores permission bits";
  ScratchDir dir;
  fs::permissions(dir.path(), fs::perms::owner_read | fs::perms::owner_exec);
  const fs::path path = dir.path() / "traces.h5";
  EXPECT_EQ(CreationMessage(path),
            "cannot create output file '" + path.string() + "': Permission denied");
  fs::permissions(dir.path(), fs::perms::owner_all);
  EXPECT_TRUE(Entries(dir.path()).empty());
}

// Simulates a full disk under an open H5File: every descriptor of this process that refers to
// the temporary (the writer's and HDF5's) is replaced with /dev/full, whose writes fail with
// ENOSPC. Root-proof, unlike permission bits; other files stay writable, as on a real full disk.
void FillDiskUnder(const fs::path& temp) {
  struct stat target {};
  ASSERT_EQ(::stat(temp.c_str(), &target), 0);
  std::vector<int> fds;
  for (const auto& entry : fs::directory_iterator("/proc/self/fd")) {
    const int fd = std::atoi(entry.path().filename().c_str());
    struct stat info {};
    if (::fstat(fd, &info) == 0 && info.st_dev == target.st_dev && info.st_ino == target.st_ino) {
      fds.push_back(fd);
    }
  }
  ASSERT_EQ(fds.size(), 2u) << "expected the writer's and HDF5's descriptors";
  const int full = ::open("/dev/full", O_WRONLY);
  ASSERT_GE(full, 0);
  for (int fd : fds) ASSERT_EQ(::dup2(full, fd), fd);
  ::close(full);
}

// FileSizeLimit (support/file_size_limit.hpp) caps the size of every file this process writes (root
// too): writes past it fail with EFBIG. Unlike /dev/full it also hits any attempt to flush the
// doomed file while discarding it.

enum class Failure { kDiskFull, kFileSizeLimit };

struct FailureCase {
  const char* name;
  Failure failure;
  std::size_t rows;
  std::string expected;  // message after "cannot write output file '<path>': "
};

// Returns the OutputError message of writing `rows` rows of q, a status and committing, with the
// failure injected once the file exists. The H5File is destroyed while the failure persists.
std::string WriteWithFailure(const fs::path& path, Failure failure, std::size_t rows) {
  const std::vector<double> data = MakeTrace(rows, kCols, 7);
  std::optional<FileSizeLimit> limit;
  return ErrorOf<OutputError>([&] {
    H5File file(path);
    if (failure == Failure::kDiskFull) FillDiskUnder(file.temp_path());
    if (failure == Failure::kFileSizeLimit) limit.emplace(256 * 1024);
    file.WriteMatrix(kRunGroup, "q", data.data(), rows, kCols, "m", kQColumns);
    file.SetStringAttribute(kRunGroup, "status", "ok");
    file.Commit();
  });
}

class H5WriterFailure : public ::testing::TestWithParam<FailureCase> {};

TEST_P(H5WriterFailure, KeepsTheEarlierFileAndLeavesHdf5Healthy) {
  ScratchDir dir;
  const fs::path path = dir.path() / "traces.h5";
  WriteExampleFile(path);
  const std::string earlier = ReadText(path);

  EXPECT_EQ(WriteWithFailure(path, GetParam().failure, GetParam().rows),
            "cannot write output file '" + path.string() + "': " + GetParam().expected);
  EXPECT_EQ(ReadText(path), earlier);
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"traces.h5"});
  // The discarded file was really closed (a half-closed one would stay listed), and the library
  // still writes files, byte for byte as before.
  EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0);
  WriteExampleFile(dir.path() / "after.h5");
  EXPECT_EQ(ReadText(dir.path() / "after.h5"), earlier);
}

// Where the first write happens decides where the failure shows: 3 MB of chunks leave the chunk
// cache inside H5Dwrite, 10 rows are flushed by H5Dclose, and an empty dataset's metadata is first
// written by Commit's H5Fflush (the case that leaves HDF5's own metadata cache unusable).
INSTANTIATE_TEST_SUITE_P(
    H5Writer, H5WriterFailure,
    ::testing::Values(
        FailureCase{"DiskFullInWrite", Failure::kDiskFull, 100000,
                    "writing dataset '/runs/harsh/proposed-asmc/q': write failed: No space left "
                    "on device"},
        FailureCase{"DiskFullInClose", Failure::kDiskFull, 10,
                    "writing dataset '/runs/harsh/proposed-asmc/q': write failed: No space left "
                    "on device"},
        FailureCase{"DiskFullInCommit", Failure::kDiskFull, 0,
                    "committing: write failed: No space left on device"},
        FailureCase{"FileSizeLimitInWrite", Failure::kFileSizeLimit, 100000,
                    "writing dataset '/runs/harsh/proposed-asmc/q': write failed: File too "
                    "large"}),
    [](const ::testing::TestParamInfo<FailureCase>& param_info) { return param_info.param.name; });

TEST(H5Writer, CallsAfterAnIoFailureAreRefused) {
  ScratchDir dir;
  const fs::path path = dir.path() / "traces.h5";
  const std::vector<double> data = MakeTrace(100000, kCols, 7);
  H5File file(path);
  FillDiskUnder(file.temp_path());
  EXPECT_THROW(file.WriteMatrix(kRunGroup, "q", data.data(), 100000, kCols, "m", kQColumns),
               OutputError);
  const std::string refused = "cannot write output file '" + path.string() +
                              "': committing: an earlier write failed: No space left on device";
  try {
    file.Commit();
    FAIL() << "Commit after a failed write accepted";
  } catch (const OutputError& error) {
    EXPECT_EQ(error.what(), refused);
  }
  EXPECT_THROW(file.SetStringAttribute("/", "status", "failed"), OutputError);
  EXPECT_FALSE(fs::exists(path));
}

// HDF5 1.10 crashes in its atexit handler when a file failed to close; a failed write must leave
// nothing that makes the process die at exit.
TEST(H5WriterDeathTest, ProcessExitsCleanlyAfterIoFailures) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        int failures = 0;
        {
          ScratchDir dir;  // removed here: std::exit below skips destructors
          const fs::path path = dir.path() / "traces.h5";
          for (std::size_t rows : {std::size_t{100000}, std::size_t{0}}) {
            const std::string message = WriteWithFailure(path, Failure::kDiskFull, rows);
            failures += message.find("No space left on device") != std::string::npos ? 1 : 0;
          }
          const std::string message = WriteWithFailure(path, Failure::kFileSizeLimit, 100000);
          failures += message.find("File too large") != std::string::npos ? 1 : 0;
        }
        std::exit(failures == 3 ? 0 : 3);  // runs HDF5's atexit handler, where it would crash
      },
      ::testing::ExitedWithCode(0), "");
}

TEST(H5Writer, EmptyDatasetsAreChunkedAndFiltered) {
  ScratchDir dir;
  const fs::path path = dir.path() / "empty.h5";
  {
    H5File file(path);
    file.WriteMatrix("/runs/s/c", "u", nullptr, 0, 2, "N", {"F_x", "F_l"});
    file.WriteVector("/runs/s/c", "t", nullptr, 0, "s", "t");
    file.Commit();
  }
  const H5FileId file = OpenForReading(path);
  H5DatasetId u(H5Dopen2(file.get(), "/runs/s/c/u", H5P_DEFAULT));
  ASSERT_TRUE(u.valid());
  EXPECT_EQ(Shape(u.get()), (std::vector<hsize_t>{0, 2}));
  EXPECT_TRUE(ReadDoubles(u.get()).empty());
  EXPECT_EQ(ReadFilters(u.get()).ids,
            (std::vector<H5Z_filter_t>{H5Z_FILTER_SHUFFLE, H5Z_FILTER_DEFLATE}));
  EXPECT_EQ(ReadStringArrayAttribute(u.get(), "columns"), (std::vector<std::string>{"F_x", "F_l"}));
  H5DatasetId t(H5Dopen2(file.get(), "/runs/s/c/t", H5P_DEFAULT));
  ASSERT_TRUE(t.valid());
  EXPECT_EQ(Shape(t.get()), (std::vector<hsize_t>{0}));
}

TEST(H5Writer, SingleColumnMatrixStaysTwoDimensional) {
  ScratchDir dir;
  const fs::path path = dir.path() / "k.h5";
  const std::vector<double> k = MakeTime(10);
  {
    H5File file(path);
    file.WriteMatrix("/r", "K", k.data(), k.size(), 1, "1", {"K"});
    file.Commit();
  }
  const H5FileId file = OpenForReading(path);
  H5DatasetId dataset(H5Dopen2(file.get(), "/r/K", H5P_DEFAULT));
  EXPECT_EQ(Shape(dataset.get()), (std::vector<hsize_t>{10, 1}));
  EXPECT_EQ(ReadFilters(dataset.get()).chunk, (std::vector<hsize_t>{10, 1}));
}

// Values with every bit pattern class a trace can hold: noise, signed zeros, infinities, NaNs with
// payloads, subnormals, the extremes.
std::vector<double> AwkwardValues(std::size_t count, unsigned seed) {
  std::vector<double> values = MakeTrace(count, 1, seed);
  const double specials[] = {0.0,
                             -0.0,
                             std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(),
                             std::bit_cast<double>(std::uint64_t{0x7ff8000000000123}),
                             std::bit_cast<double>(std::uint64_t{0xfff0000000000001}),
                             std::numeric_limits<double>::denorm_min(),
                             std::numeric_limits<double>::max(),
                             std::numeric_limits<double>::lowest()};
  for (std::size_t i = 0; i < count; i += 37) values[i] = specials[(i / 37) % std::size(specials)];
  return values;
}

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// Chunks encoded outside HDF5 (here on another thread, as the batch's workers do) and stored with
// H5Dwrite_chunk read back bit for bit through the normal H5Dread path, i.e. HDF5's own shuffle
// and deflate decoders, for one chunk, an exact multiple, a padded last chunk and wide data, and
// the file holds exactly the chunks that were encoded (one column each).
TEST(H5Writer, EncodedChunksReadBackBitExactlyThroughHdf5sFilters) {
  struct Shape2 {
    std::size_t rows, cols;
    bool vector;
    std::size_t rows_per_chunk, chunks;  // the layout's rule (h5_writer.hpp)
  };
  const std::vector<Shape2> shapes = {
      {1, 1, true, 1, 1},          {1, 4, false, 1, 4},           {65536, 1, true, 65536, 1},
      {65537, 4, false, 32769, 8}, {131072, 2, false, 65536, 4},  {10001, 9, false, 10001, 9},
      {10001, 1, true, 10001, 1},  {3000, 100, false, 3000, 100},
  };
  std::vector<std::vector<double>> values;
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    values.push_back(AwkwardValues(shapes[k].rows * shapes[k].cols, static_cast<unsigned>(k)));
  }
  std::vector<EncodedDataset> encoded;
  std::thread encoder([&] {
    for (std::size_t k = 0; k < shapes.size(); ++k) {
      const Shape2& sh = shapes[k];
      encoded.push_back(sh.vector ? EncodedDataset::Vector(values[k].data(), sh.rows)
                                  : EncodedDataset::Matrix(values[k].data(), sh.rows, sh.cols));
    }
  });
  encoder.join();

  ScratchDir dir;
  const fs::path path = dir.path() / "encoded.h5";
  {
    H5File file(path);
    for (std::size_t k = 0; k < shapes.size(); ++k) {
      const EncodedDataset& e = encoded[k];
      EXPECT_EQ(e.rows_per_chunk(), shapes[k].rows_per_chunk) << k;
      EXPECT_EQ(e.chunks().size(), shapes[k].chunks) << k;
      EXPECT_GT(e.stored_bytes(), 0u);
      std::vector<std::string> columns;
      for (std::size_t c = 0; c < shapes[k].cols; ++c) columns.push_back("c" + std::to_string(c));
      file.WriteEncoded("/r", "d" + std::to_string(k), e, "m", columns);
    }
    EXPECT_THROW(file.WriteEncoded("/r", "bad", encoded[1], "m", {"too", "few"}),
                 std::invalid_argument);
    file.Commit();
  }
  const H5FileId file = OpenForReading(path);
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    const Shape2& sh = shapes[k];
    H5DatasetId d(H5Dopen2(file.get(), ("/r/d" + std::to_string(k)).c_str(), H5P_DEFAULT));
    ASSERT_TRUE(d.valid()) << k;
    const std::vector<hsize_t> shape =
        sh.vector ? std::vector<hsize_t>{sh.rows} : std::vector<hsize_t>{sh.rows, sh.cols};
    EXPECT_EQ(Shape(d.get()), shape) << k;
    EXPECT_TRUE(SameBits(ReadDoubles(d.get()), values[k])) << "dataset " << k;
    const Filters f = ReadFilters(d.get());
    EXPECT_EQ(f.ids, (std::vector<H5Z_filter_t>{H5Z_FILTER_SHUFFLE, H5Z_FILTER_DEFLATE})) << k;
    EXPECT_EQ(f.chunk.front(), sh.rows_per_chunk) << k;
    H5DataspaceId space(H5Dget_space(d.get()));
    hsize_t stored_chunks = 0;
    ASSERT_GE(H5Dget_num_chunks(d.get(), space.get(), &stored_chunks), 0);
    EXPECT_EQ(stored_chunks, sh.chunks) << k;
    {
      H5DatatypeId type(H5Dget_type(d.get()));
      EXPECT_GT(H5Tequal(type.get(), H5T_IEEE_F64LE), 0) << k;
    }
    // A partial read (a hyperslab across a chunk boundary of the rows) decodes too.
    if (sh.rows > sh.rows_per_chunk && !sh.vector) {
      const hsize_t start[2] = {sh.rows_per_chunk - 1, 0}, count[2] = {2, sh.cols};
      H5DataspaceId file_space(H5Dget_space(d.get()));
      ASSERT_GE(
          H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), 0);
      H5DataspaceId memory(H5Screate_simple(2, count, nullptr));
      std::vector<double> two_rows(2 * sh.cols);
      ASSERT_GE(H5Dread(d.get(), H5T_NATIVE_DOUBLE, memory.get(), file_space.get(), H5P_DEFAULT,
                        two_rows.data()),
                0);
      const auto first = values[k].begin() + static_cast<std::ptrdiff_t>(start[0] * sh.cols);
      EXPECT_TRUE(SameBits(two_rows, std::vector<double>(first, first + 2 * sh.cols))) << k;
    }
  }
}

// Encoding is deterministic: the same values give the same chunk bytes on any thread.
TEST(H5Writer, EncodingIsDeterministicAcrossThreads) {
  const std::vector<double> v = AwkwardValues(10001 * 4, 7);
  const EncodedDataset here = EncodedDataset::Matrix(v.data(), 10001, 4);
  std::vector<std::vector<unsigned char>> there;
  std::thread([&] { there = EncodedDataset::Matrix(v.data(), 10001, 4).chunks(); }).join();
  EXPECT_EQ(here.chunks(), there);
}

// The encoder stores the byte planes that look incompressible and deflates the others, in one
// zlib stream per chunk: every mix decodes bit for bit through HDF5's filters. Random 64-bit
// patterns (every plane stored, the stream ends on a stored block), zeros (every plane deflated),
// a smooth signal (low planes stored, high ones deflated), and the three side by side.
TEST(H5Writer, StoredAndDeflatedPlanesReadBackBitExactly) {
  constexpr std::size_t kN = 20000;
  std::mt19937_64 engine(11);
  std::vector<double> random(kN), zeros(kN, 0.0), smooth(kN), mixed(3 * kN);
  for (std::size_t i = 0; i < kN; ++i) {
    random[i] = std::bit_cast<double>(engine());
    smooth[i] = std::sin(1e-3 * static_cast<double>(i)) + 1e-9 * static_cast<double>(i % 7);
    mixed[3 * i] = random[i];
    mixed[3 * i + 1] = zeros[i];
    mixed[3 * i + 2] = smooth[i];
  }
  const EncodedDataset random_encoded = EncodedDataset::Vector(random.data(), kN);
  const EncodedDataset zeros_encoded = EncodedDataset::Vector(zeros.data(), kN);
  const EncodedDataset smooth_encoded = EncodedDataset::Vector(smooth.data(), kN);
  const EncodedDataset mixed_encoded = EncodedDataset::Matrix(mixed.data(), kN, 3);
  const std::size_t raw = kN * sizeof(double);
  // Stored blocks cost 5 bytes per 64 KiB, the zlib frame 6: random data grows by no more.
  EXPECT_LE(random_encoded.stored_bytes(), raw + 5 * (raw / 65535 + 1) + 6 + 16);
  EXPECT_LT(zeros_encoded.stored_bytes(), raw / 100);
  EXPECT_LT(smooth_encoded.stored_bytes(), raw);
  EXPECT_EQ(mixed_encoded.chunks().size(), 3u);
  EXPECT_EQ(
      mixed_encoded.stored_bytes(),
      random_encoded.stored_bytes() + zeros_encoded.stored_bytes() + smooth_encoded.stored_bytes());
  ScratchDir dir;
  const fs::path path = dir.path() / "planes.h5";
  {
    H5File file(path);
    file.WriteEncoded("/r", "random", random_encoded, "1", {"random"});
    file.WriteEncoded("/r", "zeros", zeros_encoded, "1", {"zeros"});
    file.WriteEncoded("/r", "smooth", smooth_encoded, "1", {"smooth"});
    file.WriteEncoded("/r", "mixed", mixed_encoded, "1", {"random", "zeros", "smooth"});
    file.Commit();
  }
  const H5FileId file = OpenForReading(path);
  const std::pair<const char*, const std::vector<double>*> expected[] = {
      {"/r/random", &random}, {"/r/zeros", &zeros}, {"/r/smooth", &smooth}, {"/r/mixed", &mixed}};
  for (const auto& [name, values] : expected) {
    H5DatasetId d(H5Dopen2(file.get(), name, H5P_DEFAULT));
    ASSERT_TRUE(d.valid()) << name;
    EXPECT_TRUE(SameBits(ReadDoubles(d.get()), *values)) << name;
  }
}

// Written one second apart so that any recorded timestamp would differ.
TEST(H5Writer, RepeatedWritesAreByteIdentical) {
  ScratchDir dir;
  WriteExampleFile(dir.path() / "first.h5");
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  WriteExampleFile(dir.path() / "second.h5");
  const std::string first = ReadText(dir.path() / "first.h5");
  const std::string second = ReadText(dir.path() / "second.h5");
  ASSERT_FALSE(first.empty());
  EXPECT_TRUE(first == second) << "files differ: " << first.size() << " vs " << second.size()
                               << " bytes";
}

TEST(H5Writer, ReplacingAnAttributeKeepsTheLastValue) {
  ScratchDir dir;
  const fs::path path = dir.path() / "a.h5";
  const std::vector<double> t = MakeTime(3);
  {
    H5File file(path);
    file.SetStringAttribute("/runs/s/c", "status", "running");
    file.SetStringAttribute("/runs/s/c", "status", "ok");
    file.WriteVector("/runs/s/c", "t", t.data(), t.size(), "s", "t");
    file.SetStringAttribute("/runs/s/c/t", "note", "on a dataset");  // existing dataset
    file.SetStringArrayAttribute("/", "empty", {});
    file.Commit();
  }
  const H5FileId file = OpenForReading(path);
  H5GroupId run(H5Gopen2(file.get(), "/runs/s/c", H5P_DEFAULT));
  EXPECT_EQ(ReadStringAttribute(run.get(), "status"), "ok");
  H5DatasetId t_dataset(H5Dopen2(run.get(), "t", H5P_DEFAULT));
  EXPECT_EQ(ReadStringAttribute(t_dataset.get(), "note"), "on a dataset");
  EXPECT_TRUE(ReadStringArrayAttribute(file.get(), "empty").empty());
}

// The file of a `run` of many traced runs: once its metadata no longer fits HDF5's caches, HDF5
// reads back what it wrote. Through a write-only descriptor that read failed (EBADF), and the
// commit with it: "writing attribute 'version' of '/': read failed: Bad file descriptor".
TEST(H5Writer, AFileOfManyRunsReadsBackWhatItWrote) {
  ScratchDir dir;
  const fs::path path = dir.path() / "traces.h5";
  constexpr int kRuns = 60;
  const std::vector<double> t = MakeTime(50);
  const std::vector<double> q = MakeTrace(50, kCols, 7);
  const std::string scenario_json(2000, 'j');
  const auto group = [](int run) {
    return "/runs/s" + std::to_string(run / 2) + (run % 2 == 0 ? "/passive" : "/ngo-hong-smc");
  };
  {
    H5File file(path);
    for (int run = 0; run < kRuns; ++run) {
      file.WriteVector(group(run), "t", t.data(), t.size(), "s", "t");
      for (int k = 0; k < 17; ++k) {  // a run's 18 datasets
        file.WriteMatrix(group(run), "q" + std::to_string(k), q.data(), 50, kCols, "m, m, rad, rad",
                         kQColumns);
      }
      for (const char* name : {"status", "reason", "scenario", "controller", "gains_name"}) {
        file.SetStringAttribute(group(run), name, name);
      }
      file.SetStringAttribute(group(run), "scenario_json", scenario_json);
      file.SetStringAttribute(group(run), "gains_json", scenario_json);
      file.SetDoubleAttribute(group(run), "wall_time_s", 0.25);
      file.SetInt64Attribute(group(run), "samples", run);
    }
    file.SetStringAttribute("/", "version", "0.1.0");
    file.Commit();
  }
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"traces.h5"});
  const H5FileId file = OpenForReading(path);
  EXPECT_EQ(ReadStringAttribute(file.get(), "version"), "0.1.0");
  for (int run = 0; run < kRuns; ++run) {
    SCOPED_TRACE(group(run));
    H5GroupId run_group(H5Gopen2(file.get(), group(run).c_str(), H5P_DEFAULT));
    ASSERT_TRUE(run_group.valid());
    EXPECT_EQ(ReadStringAttribute(run_group.get(), "scenario_json"), scenario_json);
    EXPECT_EQ(ReadScalarAttribute<std::int64_t>(run_group.get(), "samples", H5T_NATIVE_INT64,
                                                H5T_INTEGER),
              run);
  }
}

TEST(H5Writer, HdfErrorsNameTheFileTheObjectAndTheFunction) {
  ScratchDir dir;
  const fs::path path = dir.path() / "dup.h5";
  const std::vector<double> t = MakeTime(3);
  H5File file(path);
  file.WriteVector("/runs/s/c", "t", t.data(), t.size(), "s", "t");
  try {
    file.WriteVector("/runs/s/c", "t", t.data(), t.size(), "s", "t");
    FAIL() << "duplicate dataset accepted";
  } catch (const OutputError& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.rfind("cannot write output file '" + path.string() +
                                "': writing dataset '/runs/s/c/t': H5Dcreate2 failed: ",
                            0),
              0u)
        << message;
    EXPECT_NE(message.find("already exists"), std::string::npos) << message;
  }
  // The failure did not poison the file: it still commits.
  file.Commit();
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"dup.h5"});
}

TEST(H5Writer, CallerMistakesAreInvalidArguments) {
  ScratchDir dir;
  H5File file(dir.path() / "bad.h5");
  const std::vector<double> q = MakeTrace(2, 2, 1);
  try {
    file.WriteMatrix("/r", "q", q.data(), 2, 2, "m", {"only one"});
    FAIL() << "column count mismatch accepted";
  } catch (const std::invalid_argument& error) {
    EXPECT_STREQ(error.what(), "dataset 'q': 1 column names for 2 columns");
  }
  EXPECT_THROW(file.WriteMatrix("/r", "q", nullptr, 2, 2, "m", {"a", "b"}), std::invalid_argument);
  EXPECT_THROW(file.WriteMatrix("/r", "q", q.data(), 2, 0, "m", {}), std::invalid_argument);
  EXPECT_THROW(file.WriteVector("/r", "a/b", q.data(), 2, "m", "a"), std::invalid_argument);
  EXPECT_THROW(file.CreateGroup("/runs/../x"), std::invalid_argument);
  EXPECT_THROW(file.SetDoubleAttribute("/r", "", 1.0), std::invalid_argument);
}

TEST(H5Writer, MovedFromAndCommittedFilesRejectUse) {
  ScratchDir dir;
  const fs::path path = dir.path() / "moved.h5";
  H5File original(path);
  H5File moved(std::move(original));
  EXPECT_THROW(original.CreateGroup("/x"), std::logic_error);  // NOLINT(bugprone-use-after-move)
  moved.CreateGroup("/x");
  moved.Commit();
  EXPECT_THROW(moved.Commit(), std::logic_error);
  EXPECT_THROW(moved.SetInt64Attribute("/", "n", 1), std::logic_error);
  EXPECT_EQ(Entries(dir.path()), std::set<std::string>{"moved.h5"});
}

// The standard tool must read the layout: types, shapes, chunking and filters.
TEST(H5Writer, H5dumpReadsTheLayout) {
  if (std::system("command -v h5dump > /dev/null 2>&1") != 0) GTEST_SKIP() << "no h5dump";
  ScratchDir dir;
  const fs::path path = dir.path() / "traces.h5";
  WriteExampleFile(path);
  const std::string command = "h5dump -p -H '" + path.string() + "' 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buffer[4096];
  while (const std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) output.append(buffer, n);
  const int status = ::pclose(pipe);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << output;
  for (const char* expected : {"GROUP \"proposed-asmc\"", "DATASET \"q\"", "H5T_IEEE_F64LE",
                               "DATASPACE  SIMPLE { ( 5000, 4 ) / ( 5000, 4 ) }",
                               "CHUNKED ( 5000, 1 )", "SHUFFLE", "COMPRESSION DEFLATE { LEVEL 1 }",
                               "ATTRIBUTE \"columns\"", "H5T_CSET_UTF8", "H5T_VARIABLE"}) {
    EXPECT_NE(output.find(expected), std::string::npos) << "missing " << expected << "\n" << output;
  }
}

}  // namespace
// h5_writer.hpp's THREAD SAFETY note describes the linked libhdf5: the library agrees with the
// headers it was compiled against, and Debian 12's is the thread-safe build the note names.
TEST(H5Library, LinkedLibraryIsTheThreadSafeBuildTheNoteDescribes) {
#ifdef H5_HAVE_THREADSAFE
  const bool headers_thread_safe = true;
#else
  const bool headers_thread_safe = false;
#endif
  EXPECT_EQ(Hdf5LibraryIsThreadSafe(), headers_thread_safe)
      << "the linked libhdf5 is not the build of the headers";
  EXPECT_TRUE(Hdf5LibraryIsThreadSafe())
      << "this libhdf5 is not thread-safe: the process-wide lock of h5_writer.cpp is then what "
         "keeps concurrent H5File objects apart; update the THREAD SAFETY note of h5_writer.hpp";
}

}  // namespace cranebench
