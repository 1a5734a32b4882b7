#include "output/trace_encoding.hpp"

#include <libdeflate.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

namespace cranebench {
namespace {

// One column per chunk, at most 512 KiB (65536 rows): HDF5's default chunk cache holds one (1 MiB).
constexpr std::size_t kMaxChunkBytes = 512 * 1024;
constexpr std::size_t kMaxChunkRows = kMaxChunkBytes / sizeof(double);

// H5Dwrite_chunk stores bytes as they are, without HDF5's conversion from the memory type: the
// chunks hold native doubles, which must be the file's IEEE little-endian ones.
static_assert(std::endian::native == std::endian::little,
              "EncodedDataset stores native doubles as H5T_IEEE_F64LE");

struct CompressorDeleter {
  void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
};
using Compressor = std::unique_ptr<libdeflate_compressor, CompressorDeleter>;

// One compressor per thread, made on first use (about 0.5 MB of state, reused for every chunk).
libdeflate_compressor* ThreadCompressor() {
  thread_local const Compressor compressor(libdeflate_alloc_compressor(kTraceDeflateLevel));
  if (!compressor) throw std::bad_alloc();
  return compressor.get();
}

// HDF5's shuffle filter for 8-byte elements, fused with taking column `col` of row-major data:
// byte b of element e goes to b·n + e, so that the slowly varying sign/exponent bytes of
// neighbouring values sit side by side for deflate. Elements [count, n) are the zero padding of
// an edge chunk.
void ShuffleColumn(const double* data, std::size_t cols, std::size_t col, std::size_t count,
                   std::size_t n, unsigned char* out) {
  for (std::size_t e = 0; e < count; ++e) {
    const auto bits = std::bit_cast<std::uint64_t>(data[e * cols + col]);
    for (std::size_t b = 0; b < sizeof(double); ++b) {
      out[b * n + e] = static_cast<unsigned char>(bits >> (8 * b));
    }
  }
  for (std::size_t b = 0; b < sizeof(double); ++b) {
    std::fill(out + b * n + count, out + (b + 1) * n, static_cast<unsigned char>(0));
  }
}

// Whether deflate would gain less than ~6 % on a byte plane: its order-0 entropy, estimated from
// every 4th byte with the Miller–Madow bias correction ((K − 1)/(2m ln 2) for K distinct values
// in m samples), above 7.5 bits per byte. The low mantissa bytes of simulated doubles are such
// planes: deflate spends most of its time on them for next to nothing (on the shipped matrix 7.5
// instead of 7.9 costs 0.2 % of size and saves ~9 % of the encoding: docs/performance.md).
bool LooksIncompressible(const unsigned char* plane, std::size_t n) {
  constexpr std::size_t kStride = 4;
  std::uint32_t count[256] = {};
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; i += kStride, ++m) ++count[plane[i]];
  double bits = 0.0;
  int distinct = 0;
  for (const std::uint32_t c : count) {
    if (c == 0) continue;
    ++distinct;
    const double p = static_cast<double>(c) / static_cast<double>(m);
    bits -= p * std::log2(p);
  }
  bits += (distinct - 1) / (2.0 * static_cast<double>(m) * std::numbers::ln2);
  return bits > 7.5;
}

// The layout's chunk rows (see the header): the fewest chunks of ≤ 65536 rows (one column,
// ≤ 512 KiB), rows spread evenly over them so the zero-padded tail of the last is under one row
// per chunk.
std::size_t RowsPerChunk(std::size_t rows) {
  if (rows == 0) return 1;
  const std::size_t chunks = (rows + kMaxChunkRows - 1) / kMaxChunkRows;
  return (rows + chunks - 1) / chunks;
}

}  // namespace

// One zlib stream (RFC 1950) of `bytes` shuffled bytes of n-element planes: the leading planes
// that look incompressible as stored deflate blocks (RFC 1951 §3.2.4, BTYPE 00), the rest
// deflated by libdeflate as the final block(s), then the Adler-32 of the whole chunk. Any
// inflater, HDF5's deflate filter among them, decodes it; only the encoder's effort is spared.
std::vector<unsigned char> EncodeShuffledChunk(libdeflate_compressor* compressor,
                                               const unsigned char* in, std::size_t n) {
  constexpr std::size_t kMaxStoredBlock = 65535;
  const std::size_t bytes = n * sizeof(double);
  std::size_t planes = 0;
  while (planes < sizeof(double) && LooksIncompressible(in + planes * n, n)) ++planes;
  const std::size_t stored = planes * n, rest = bytes - stored;
  const std::size_t blocks = (stored + kMaxStoredBlock - 1) / kMaxStoredBlock;
  // Assembled in a per-thread buffer that only grows, then copied out at its exact size: a
  // zero-filled vector of the bound per chunk cost a memset and fresh pages for nothing.
  thread_local std::vector<unsigned char> scratch;
  const std::size_t bound =
      2 + stored + 5 * blocks + libdeflate_deflate_compress_bound(compressor, rest) + 4;
  if (scratch.size() < bound) scratch.resize(bound);
  unsigned char* out = scratch.data();
  std::size_t k = 0;
  out[k++] = 0x78;  // CMF: deflate, 32 KiB window
  out[k++] = 0x01;  // FLG: fastest, no dictionary; (0x78·256 + 0x01) mod 31 = 0
  for (std::size_t first = 0; first < stored; first += kMaxStoredBlock) {
    const std::size_t len = std::min(kMaxStoredBlock, stored - first);
    // BFINAL (set on the last block when nothing is deflated), BTYPE 00, padded to the byte.
    out[k++] = rest == 0 && first + len == stored ? 1 : 0;
    out[k++] = static_cast<unsigned char>(len);
    out[k++] = static_cast<unsigned char>(len >> 8);
    out[k++] = static_cast<unsigned char>(~len);
    out[k++] = static_cast<unsigned char>(~len >> 8);
    std::memcpy(out + k, in + first, len);
    k += len;
  }
  if (rest > 0) {
    // 0 means the output did not fit, which the bound rules out; checked all the same.
    const std::size_t size =
        libdeflate_deflate_compress(compressor, in + stored, rest, out + k, bound - k);
    if (size == 0)
      throw std::runtime_error("libdeflate_deflate_compress: output exceeds its bound");
    k += size;
  }
  const std::uint32_t adler = libdeflate_adler32(1, in, bytes);
  for (int shift = 24; shift >= 0; shift -= 8)
    out[k++] = static_cast<unsigned char>(adler >> shift);
  return std::vector<unsigned char>(out, out + k);
}

EncodedDataset EncodedDataset::Matrix(const double* data, std::size_t rows, std::size_t cols) {
  return EncodedDataset(data, rows, cols, /*as_vector=*/false);
}

EncodedDataset EncodedDataset::Vector(const double* data, std::size_t length) {
  return EncodedDataset(data, length, 1, /*as_vector=*/true);
}

EncodedDataset::EncodedDataset(const double* data, std::size_t rows, std::size_t cols,
                               bool as_vector)
    : rows_(rows), cols_(cols), as_vector_(as_vector) {
  if (cols == 0) throw std::invalid_argument("cols must be >= 1");
  if (data == nullptr && rows > 0) {
    throw std::invalid_argument("null data for " + std::to_string(rows) + " rows");
  }
  if (rows > std::numeric_limits<std::size_t>::max() / sizeof(double) / cols) {
    throw std::invalid_argument("rows * cols overflows");
  }
  rows_per_chunk_ = RowsPerChunk(rows);
  if (rows == 0) return;
  const std::size_t n = rows_per_chunk_;
  thread_local std::vector<unsigned char> shuffled;  // grows only, like EncodeChunk's buffer
  if (shuffled.size() < n * sizeof(double)) shuffled.resize(n * sizeof(double));
  chunks_.reserve(((rows + n - 1) / n) * cols);
  for (std::size_t first = 0; first < rows; first += n) {
    for (std::size_t col = 0; col < cols; ++col) {
      ShuffleColumn(data + first * cols, cols, col, std::min(n, rows - first), n, shuffled.data());
      chunks_.push_back(EncodeShuffledChunk(ThreadCompressor(), shuffled.data(), n));
    }
  }
}

EncodedDataset EncodedDataset::FromChunks(std::size_t rows, std::size_t cols, bool as_vector,
                                          std::vector<std::vector<unsigned char>> chunks) {
  if (cols == 0) throw std::invalid_argument("cols must be >= 1");
  if (as_vector && cols != 1) throw std::invalid_argument("a vector has one column");
  EncodedDataset d(nullptr, 0, cols, as_vector);  // no rows: encodes nothing
  d.rows_ = rows;
  d.rows_per_chunk_ = RowsPerChunk(rows);
  const std::size_t row_chunks = rows == 0 ? 0 : (rows + d.rows_per_chunk_ - 1) / d.rows_per_chunk_;
  if (chunks.size() / cols != row_chunks || chunks.size() % cols != 0) {
    throw std::invalid_argument(std::to_string(chunks.size()) + " chunks for " +
                                std::to_string(rows) + " rows of " + std::to_string(cols) +
                                " column(s)");
  }
  d.chunks_ = std::move(chunks);
  return d;
}

std::size_t EncodedDataset::stored_bytes() const {
  std::size_t total = 0;
  for (const std::vector<unsigned char>& c : chunks_) total += c.size();
  return total;
}

}  // namespace cranebench
