// The guarded HDF5 file driver (h5_writer.hpp, "I/O failures"): sec2's semantics and feature
// flags (hence sec2's bytes) on a duplicate of the TemporaryOutputFile descriptor, except that it
// never reports a write, truncate or close failure to HDF5. HDF5 1.10 does not survive a failed
// write during a flush or close, so the driver records the first failing call and errno in the
// file's IoGuard and from then on keeps writes in memory (reads see them): HDF5 stays consistent
// and the file can be discarded cleanly. H5File checks the record after every call.
//
// Private to output/*.cpp (it includes <hdf5.h>).
#pragma once

#include <hdf5.h>

#include <cstddef>
#include <vector>

namespace cranebench::h5_detail {

// Shared between H5File and the driver callbacks of its file. `diverted` is set by the first
// failure or by H5File::Discard; from then on writes land in `patches` instead of the disk, so
// HDF5 keeps reading what it wrote and every flush and close succeeds.
struct IoGuard {
  struct Patch {
    haddr_t address;
    std::vector<unsigned char> bytes;
  };

  int error_number = 0;          // of the first failed system call; 0 while all succeeded
  const char* failed_call = "";  // "write", "truncate", "read", "open" or "close"
  bool diverted = false;
  std::vector<Patch> patches;  // in write order: a later patch wins where they overlap

  // Records the first failure (later ones keep it) and diverts every later write.
  void Fail(const char* call, int error);
  // Copies the patches over `size` bytes read from `address` into `buffer`.
  void Overlay(haddr_t address, unsigned char* buffer, std::size_t size) const;
};

// The file access list's driver info (H5Pset_driver), copied by HDF5 with memcpy.
struct DriverConfig {
  int fd;  // open for reading and writing (the driver's open refuses another); duplicated
  IoGuard* guard;
};

// The driver's id: registered on first use, and again if the library was closed (H5close) in
// between. Call under Hdf5Lock. Negative when registration failed (HDF5's error stack says why).
hid_t GuardedDriverId();

}  // namespace cranebench::h5_detail
