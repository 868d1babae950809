// Optional modules: code with heavy dependencies, loaded only when a file needs it (private).
//
// FFmpeg (video in and out) and OpenVDB (.vdb frames) bring 130 shared
// libraries between them; linked into the program, the dynamic loader maps and
// relocates them at every start: 40 of the 50 ms that `kcgmm --version` took.
// So they are built as modules (libkcgmm_ffmpeg.so, libkcgmm_openvdb.so) that
// the program opens with dlopen the first time it reads a video or a .vdb file.
//
// A module is looked for, in this order, in
//   $KCGMM_MODULE_DIR (when set),
//   <the program's folder>/<its path to the install's module folder> (bin/ → lib/kcgmm),
//   the same from the folder of the shared object holding this code (the Python module),
//   <either folder>/<the installed Python module's path to it> (lib/python3.11/dist-packages → lib/kcgmm),
//   <either folder>/../lib/kcgmm (the build tree: build/bin, build/python → build/lib/kcgmm),
//   the install's module folder (CMAKE_INSTALL_FULL_LIBDIR/kcgmm).
#pragma once

#include <kcgmm/core/error.hpp>

#include <string>
#include <vector>

namespace kcgmm::io {

// The folders searched, in order, without duplicates (existing or not).
std::vector<std::string> module_search_dirs();

// The address of `symbol` in the module lib<module>.so, opened once per process
// (thread-safe; a module stays loaded). When the module is missing or does not
// load, throws InputError(file, "<needed_for> needs the module lib<module>.so: ...")
// naming the folders searched and dlerror's reason.
void* module_symbol(const std::string& module, const std::string& symbol, const std::string& file,
                    const std::string& needed_for);

// The table a module exports: Entry names its module and entry symbol
// (Entry::kModule, Entry::kSymbol, the function returning `const Entry*`) and its
// interface version (Entry::kVersion, and the table's own `version`). Throws
// InputError(file, ...) when the module cannot be had or is of another build.
template <class Entry>
const Entry& module_entry(const std::string& file, const std::string& needed_for) {
  using EntryFunction = const Entry* (*)();
  const auto entry_function =
      reinterpret_cast<EntryFunction>(module_symbol(Entry::kModule, Entry::kSymbol, file, needed_for));
  const Entry* entry = entry_function();
  if (!entry || entry->version != Entry::kVersion)
    throw InputError(file, needed_for + ": the module lib" + std::string(Entry::kModule) +
                               ".so is of another kcgmm build (interface version " +
                               std::to_string(entry ? entry->version : 0) + ", need " +
                               std::to_string(Entry::kVersion) + ")");
  return *entry;
}

// True when lib<module>.so is loaded in this process (tests: a program that
// reads no video does not load FFmpeg).
bool module_loaded(const std::string& module);

}  // namespace kcgmm::io
