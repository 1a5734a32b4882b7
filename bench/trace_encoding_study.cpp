// Trace encoding study: what each way of storing the traces costs and weighs, on real traces.
//
//   cranebench_trace_encoding_study TRACES.h5 [--repeat N]
//
// Reads every dataset of every run of a traces.h5 (e.g. the shipped matrix:
// `cranebench run --trace-every 10 --integrator erk`), then encodes
// them again in each candidate way and prints a Markdown table: the encoded size of all runs and
// the thread CPU time of the encoding per run (the fastest of N repetitions). Every candidate uses
// only HDF5's standard shuffle and deflate filters, so each would be readable by any HDF5 reader;
// each encoded chunk is decoded again (libdeflate, then the shuffle undone) and compared with the
// values bit for bit before it counts. The candidates:
//   - chunk shape: `rows` = up to N rows × all columns of the dataset (the layout before), `cols`
//     = up to N rows × one column (the layout now);
//   - shuffle on or off; libdeflate level 1..6;
//   - `planes`: the leading shuffled byte planes whose sampled entropy is above 7.5 bits/byte go
//     into stored deflate blocks, the rest is deflated (the layout now);
//   - the row `shipped encoder` is EncodedDataset itself (output/trace_encoding.hpp).
// A second table splits the shipped encoder's size and CPU by dataset (what is stored).
// Not a Google Benchmark: one pass over a file, as bench/README.md describes.
#include <hdf5.h>
#include <libdeflate.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "output/trace_encoding.hpp"

namespace {

struct Dataset {
  std::string name;
  std::vector<double> values;  // row-major
  std::size_t rows = 0, cols = 1;
  bool vector = false;
};
using Run = std::vector<Dataset>;

double ThreadCpu() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

herr_t ReadDataset(hid_t group, const char* name, const H5L_info_t*, void* op) {
  auto* run = static_cast<Run*>(op);
  const hid_t d = H5Dopen2(group, name, H5P_DEFAULT);
  if (d < 0) return -1;
  const hid_t space = H5Dget_space(d);
  hsize_t dims[2] = {0, 1};
  const int rank = H5Sget_simple_extent_dims(space, dims, nullptr);
  Dataset ds;
  ds.name = name;
  ds.rows = dims[0];
  ds.cols = rank == 2 ? dims[1] : 1;
  ds.vector = rank == 1;
  ds.values.resize(ds.rows * ds.cols);
  const herr_t read = ds.values.empty() ? 0
                                        : H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL,
                                                  H5P_DEFAULT, ds.values.data());
  H5Sclose(space);
  H5Dclose(d);
  if (read < 0) return -1;
  run->push_back(std::move(ds));
  return 0;
}

herr_t ReadController(hid_t group, const char* name, const H5L_info_t*, void* op) {
  auto* runs = static_cast<std::vector<Run>*>(op);
  const hid_t g = H5Gopen2(group, name, H5P_DEFAULT);
  if (g < 0) return -1;
  runs->emplace_back();
  const herr_t status =
      H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, nullptr, ReadDataset, &runs->back());
  H5Gclose(g);
  return status;
}

herr_t ReadScenario(hid_t group, const char* name, const H5L_info_t*, void* op) {
  const hid_t g = H5Gopen2(group, name, H5P_DEFAULT);
  if (g < 0) return -1;
  const herr_t status = H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, nullptr, ReadController, op);
  H5Gclose(g);
  return status;
}

std::vector<Run> ReadRuns(const std::string& path) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) throw std::runtime_error("cannot open '" + path + "' as an HDF5 file");
  const hid_t runs_group = H5Gopen2(file, "/runs", H5P_DEFAULT);
  std::vector<Run> runs;
  const herr_t status = runs_group < 0 ? -1
                                       : H5Literate(runs_group, H5_INDEX_NAME, H5_ITER_INC, nullptr,
                                                    ReadScenario, &runs);
  if (runs_group >= 0) H5Gclose(runs_group);
  H5Fclose(file);
  if (status < 0 || runs.empty()) throw std::runtime_error("no readable /runs in '" + path + "'");
  return runs;
}

struct Candidate {
  std::string name;
  bool columns;          // one column per chunk
  std::size_t max_rows;  // rows per chunk at most (and ≤ 512 KiB)
  bool shuffle;
  int level;
  bool planes;           // incompressible leading planes stored
  bool shipped = false;  // EncodedDataset itself
};

struct CompressorDeleter {
  void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
};

// One zlib stream of `bytes` bytes (n-element planes when shuffled); returns its size. `planes`:
// the shipped encoder's stream (stored planes, then deflate) at this compressor's level.
std::size_t Compress(libdeflate_compressor* c, const unsigned char* in, std::size_t bytes,
                     std::size_t n, bool planes, std::vector<unsigned char>* out) {
  if (planes) {
    *out = cranebench::EncodeShuffledChunk(c, in, n);
    return out->size();
  }
  out->resize(libdeflate_zlib_compress_bound(c, bytes));
  return libdeflate_zlib_compress(c, in, bytes, out->data(), out->size());
}

void Shuffle(const unsigned char* in, std::size_t elements, unsigned char* out) {
  for (std::size_t b = 0; b < sizeof(double); ++b) {
    for (std::size_t e = 0; e < elements; ++e) {
      out[b * elements + e] = in[e * sizeof(double) + b];
    }
  }
}

struct Outcome {
  std::size_t bytes = 0;
  double cpu_s = 0.0;
};

// Encodes every dataset of every run once; `verify` decodes and compares each chunk (not timed).
Outcome EncodeAll(const std::vector<Run>& runs, const Candidate& k, bool verify) {
  Outcome out;
  if (k.shipped) {
    const double start = ThreadCpu();
    for (const Run& run : runs) {
      for (const Dataset& d : run) {
        const cranebench::EncodedDataset e =
            d.vector ? cranebench::EncodedDataset::Vector(d.values.data(), d.rows)
                     : cranebench::EncodedDataset::Matrix(d.values.data(), d.rows, d.cols);
        out.bytes += e.stored_bytes();
      }
    }
    out.cpu_s = ThreadCpu() - start;
    return out;
  }
  const std::unique_ptr<libdeflate_compressor, CompressorDeleter> compressor(
      libdeflate_alloc_compressor(k.level));
  const std::unique_ptr<libdeflate_decompressor, void (*)(libdeflate_decompressor*)> decompressor(
      libdeflate_alloc_decompressor(), libdeflate_free_decompressor);
  std::vector<double> chunk;
  std::vector<unsigned char> shuffled, encoded, decoded;
  double cpu = 0.0;
  for (const Run& run : runs) {
    for (const Dataset& d : run) {
      if (d.rows == 0) continue;
      const std::size_t chunk_cols = k.columns ? 1 : d.cols;
      const std::size_t limit = std::min(
          k.max_rows, std::max<std::size_t>(1, 512 * 1024 / (sizeof(double) * chunk_cols)));
      const std::size_t count = (d.rows + limit - 1) / limit;
      const std::size_t rows_per_chunk = (d.rows + count - 1) / count;
      const std::size_t n = rows_per_chunk * chunk_cols;
      chunk.resize(n);
      shuffled.resize(n * sizeof(double));
      for (std::size_t col = 0; col < (k.columns ? d.cols : 1); ++col) {
        for (std::size_t first = 0; first < d.rows; first += rows_per_chunk) {
          const double start = ThreadCpu();
          const std::size_t rows = std::min(rows_per_chunk, d.rows - first);
          std::fill(chunk.begin(), chunk.end(), 0.0);
          for (std::size_t r = 0; r < rows; ++r) {
            if (k.columns) {
              chunk[r] = d.values[(first + r) * d.cols + col];
            } else {
              std::copy_n(d.values.data() + (first + r) * d.cols, d.cols,
                          chunk.data() + r * d.cols);
            }
          }
          const auto* raw = reinterpret_cast<const unsigned char*>(chunk.data());
          const unsigned char* in = raw;
          if (k.shuffle) {
            Shuffle(raw, n, shuffled.data());
            in = shuffled.data();
          }
          const std::size_t size =
              Compress(compressor.get(), in, n * sizeof(double), n, k.planes, &encoded);
          cpu += ThreadCpu() - start;
          if (size == 0) throw std::runtime_error(k.name + ": compression failed");
          out.bytes += size;
          if (verify) {
            decoded.resize(n * sizeof(double));
            std::size_t got = 0;
            if (libdeflate_zlib_decompress(decompressor.get(), encoded.data(), size, decoded.data(),
                                           decoded.size(), &got) != LIBDEFLATE_SUCCESS ||
                got != decoded.size() || std::memcmp(decoded.data(), in, got) != 0) {
              throw std::runtime_error(k.name + ": a chunk does not decode to its values");
            }
          }
        }
      }
    }
  }
  out.cpu_s = cpu;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Trace encoding study: size and CPU of each way of storing a traces.h5's data"};
  std::string path;
  int repeat = 3;
  app.add_option("traces", path, "a cranebench traces.h5")->required();
  app.add_option("--repeat", repeat, "repetitions; the fastest is reported")
      ->check(CLI::Range(1, 100));
  CLI11_PARSE(app, argc, argv);
  try {
    const std::vector<Run> runs = ReadRuns(path);
    std::size_t raw = 0;
    for (const Run& run : runs) {
      for (const Dataset& d : run) raw += d.values.size() * sizeof(double);
    }
    std::vector<Candidate> candidates;
    for (int level = 1; level <= 6; ++level) {
      candidates.push_back({"rows ≤ 4096 × all columns, shuffle", false, 4096, true, level, false});
    }
    candidates.push_back({"rows ≤ 4096 × all columns, no shuffle", false, 4096, false, 1, false});
    candidates.push_back({"rows ≤ 1024 × all columns, shuffle", false, 1024, true, 1, false});
    candidates.push_back(
        {"rows ≤ 4096 × all columns, shuffle, planes", false, 4096, true, 1, true});
    for (int level = 1; level <= 6; level += (level == 1 ? 1 : 2)) {
      candidates.push_back({"rows ≤ 65536 × 1 column, shuffle", true, 65536, true, level, false});
    }
    candidates.push_back({"rows ≤ 65536 × 1 column, no shuffle", true, 65536, false, 1, false});
    candidates.push_back({"rows ≤ 4096 × 1 column, shuffle, planes", true, 4096, true, 1, true});
    for (int level = 1; level <= 6; level += (level == 1 ? 1 : 2)) {
      candidates.push_back(
          {"rows ≤ 65536 × 1 column, shuffle, planes", true, 65536, true, level, true});
    }
    candidates.push_back({"shipped encoder (EncodedDataset)", true, 65536, true, 1, true, true});
    std::printf("%zu runs, %.1f MB of doubles; CPU: thread time per run, fastest of %d\n\n",
                runs.size(), 1e-6 * static_cast<double>(raw), repeat);
    std::printf("| chunks and filters | deflate level | size [MB] | of raw | CPU per run [ms] |\n");
    std::printf("|---|---:|---:|---:|---:|\n");
    for (const Candidate& k : candidates) {
      Outcome best = EncodeAll(runs, k, /*verify=*/true);
      for (int r = 0; r < repeat; ++r) {
        const Outcome o = EncodeAll(runs, k, false);
        best.cpu_s = r == 0 ? o.cpu_s : std::min(best.cpu_s, o.cpu_s);
      }
      std::printf("| %s | %d | %.2f | %.3f | %.1f |\n", k.name.c_str(), k.level,
                  1e-6 * static_cast<double>(best.bytes),
                  static_cast<double>(best.bytes) / static_cast<double>(raw),
                  1e3 * best.cpu_s / static_cast<double>(runs.size()));
    }
    // What is stored: the shipped encoder by dataset, over all runs.
    std::printf("\n| dataset | columns | size [MB] | of raw | CPU per run [ms] |\n");
    std::printf("|---|---:|---:|---:|---:|\n");
    for (std::size_t k = 0; k < runs.front().size(); ++k) {
      const std::string& name = runs.front()[k].name;
      std::vector<Run> one;
      std::size_t one_raw = 0;
      for (const Run& run : runs) {
        for (const Dataset& d : run) {
          if (d.name != name) continue;
          one.push_back({d});
          one_raw += d.values.size() * sizeof(double);
        }
      }
      const Candidate shipped{"shipped", true, 65536, true, 1, true, true};
      Outcome best = EncodeAll(one, shipped, false);
      for (int r = 1; r < repeat; ++r)
        best.cpu_s = std::min(best.cpu_s, EncodeAll(one, shipped, false).cpu_s);
      std::printf("| %s | %zu | %.2f | %.3f | %.2f |\n", name.c_str(), runs.front()[k].cols,
                  1e-6 * static_cast<double>(best.bytes),
                  static_cast<double>(best.bytes) / static_cast<double>(one_raw),
                  1e3 * best.cpu_s / static_cast<double>(runs.size()));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cranebench_trace_encoding_study: %s\n", e.what());
    return 2;
  }
  return 0;
}
