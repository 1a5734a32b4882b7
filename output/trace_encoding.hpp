// The trace chunk encoding of the HDF5 layout (h5_writer.hpp, "Layout"): a dataset's values cut
// into chunks of one column × at most 65536 rows (≤ 512 KiB, which fits HDF5's default 1 MiB
// chunk cache), the rows split evenly over the fewest such chunks (100001 rows: 2 chunks of 50001,
// not 65536 + 34465 padded to 65536), each chunk byte-shuffled as HDF5's shuffle filter does, then
// written as a zlib-format stream that HDF5's deflate filter and every other zlib inflater decode:
// the shuffled byte planes that look incompressible (the low mantissa bytes, by a sampled entropy
// estimate) go into stored blocks, the others are deflated by libdeflate. An empty dataset
// (rows == 0) gets one-row chunks. H5File stores the chunks as they are (H5Dwrite_chunk).
//
// No function here calls HDF5, so encoding runs on any thread, concurrently with the writer:
// RunBatch encodes each run's traces on the worker that simulated it.
#pragma once

#include <cstddef>
#include <vector>

struct libdeflate_compressor;

namespace cranebench {

// The deflate level written into the datasets' filter pipeline and used for the deflated byte
// planes (measured: docs/performance.md "Output cost and parallel scaling").
inline constexpr int kTraceDeflateLevel = 1;

// A dataset's values as they are stored: its chunks (see the layout above) shuffled and deflated,
// each a complete zlib stream (stored and deflated blocks) of a full chunk (the last one
// zero-padded, as HDF5 pads an edge chunk). Making one calls no HDF5 function, so it is safe on any
// thread, concurrently with the writer: RunBatch encodes each run's traces on the worker that
// simulated it.
class EncodedDataset {
 public:
  // Row-major rows×cols doubles (cols ≥ 1; data may be null iff rows == 0), stored as a 2-D
  // dataset, or with Vector as a 1-D one of `length` values. Throws std::invalid_argument for the
  // same caller mistakes as H5File::WriteMatrix, std::bad_alloc when memory runs out.
  static EncodedDataset Matrix(const double* data, std::size_t rows, std::size_t cols);
  static EncodedDataset Vector(const double* data, std::size_t length);
  // A dataset encoded elsewhere, from its parts as the accessors below give them (a run isolated in
  // a worker process sends them to the batch: harness/batch/isolated_run.hpp). Throws
  // std::invalid_argument when they do not make a dataset of the layout: cols 0, a vector of more
  // than one column, or not the chunk count of rows × cols.
  static EncodedDataset FromChunks(std::size_t rows, std::size_t cols, bool as_vector,
                                   std::vector<std::vector<unsigned char>> chunks);

  std::size_t rows() const { return rows_; }
  std::size_t cols() const { return cols_; }
  bool as_vector() const { return as_vector_; }
  std::size_t rows_per_chunk() const { return rows_per_chunk_; }
  // Every chunk is one column of rows_per_chunk() rows, in the row-major order of the chunk
  // grid: chunk k holds rows [chunk_first_row(k), + rows_per_chunk()) of column chunk_column(k).
  const std::vector<std::vector<unsigned char>>& chunks() const { return chunks_; }
  std::size_t chunk_first_row(std::size_t k) const { return (k / cols_) * rows_per_chunk_; }
  std::size_t chunk_column(std::size_t k) const { return k % cols_; }
  std::size_t stored_bytes() const;

 private:
  EncodedDataset(const double* data, std::size_t rows, std::size_t cols, bool as_vector);

  std::size_t rows_ = 0, cols_ = 0;
  bool as_vector_ = false;
  std::size_t rows_per_chunk_ = 1;
  std::vector<std::vector<unsigned char>> chunks_;
};

// One shuffled chunk of n doubles (HDF5's shuffle: n-byte planes, lowest byte first) as the
// layout's zlib stream, deflating with `compressor` (EncodedDataset: a level-1 one per thread;
// bench/trace_encoding_study.cpp tries other levels). No HDF5 call.
std::vector<unsigned char> EncodeShuffledChunk(libdeflate_compressor* compressor,
                                               const unsigned char* shuffled, std::size_t n);

}  // namespace cranebench
