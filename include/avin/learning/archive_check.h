#pragma once
// A Torch-free check of LibTorch archives (model files, training checkpoints) BEFORE LibTorch parses
// them. LibTorch 1.13 trusts its input: it builds tensors from the sizes data.pkl declares without
// comparing them with the records it reads (an emptied data/<key> record makes torch::isfinite read
// past the storage), and its reader skips the zip CRC-32 checks (one changed byte in the TorchScript
// code under code/ makes ScriptTypeParser segfault). These checks turn such files into an
// avin::InputError that names the file, the entry and the problem.
//
// What is verified (see checkTorchArchiveBytes):
//  - the file: a regular file (a FIFO, directory or device is refused before it is opened), not
//    empty, at most MAX_TORCH_ARCHIVE_BYTES;
//  - the zip structure: end-of-central-directory record (with comment, with the zip64 end record and
//    locator that LibTorch's writer always adds), single disk, every central-directory entry agrees
//    with its local header (name, flags, method, sizes, CRC; data descriptors), all entries lie in
//    the file before the central directory and do not overlap, no duplicate names, no encryption,
//    no zip64 entries (only needed beyond 4 GiB);
//  - compression: stored entries only, except the TorchScript sources under <archive>/code/, which
//    LibTorch's writer deflates; those are inflated by a bounded decoder of our own;
//  - integrity: the CRC-32 of every entry's (uncompressed) data;
//  - layout: every entry lies under one top folder <archive>/; <archive>/data.pkl and
//    <archive>/version exist; the version is a small decimal number;
//  - tensors: data.pkl and constants.pkl are scanned as pickles (protocol 2, the opcodes LibTorch
//    writes; anything else is an error); every persistent storage reference
//    ('storage', torch.<Type>Storage, key, location, numel) must name an existing record
//    <archive>/data/<key> (constants: <archive>/constants/<key> or data/<key>) of at least
//    numel * element-size bytes, and every torch._utils._rebuild_tensor_v2 view (offset, sizes,
//    strides) must fit in its storage;
//  - code: the code/**.py entries are valid UTF-8 printable text; code/**.debug_pkl entries are
//    well-formed pickles without tensor references.
//
// Trust: like any pickle-based format, a deliberately crafted model file remains trusted input.
// These checks stop accidental corruption (truncation, bit rot, a wrong file, a partly rewritten
// archive), not an attacker who can write a consistent archive that LibTorch then executes.
#include <cstdint>
#include <string>
#include <string_view>

namespace avin::learning
{
    /** Largest archive accepted (2 GiB): this project's models and checkpoints are a few MB, and every
     *  zip offset then fits the classic 32-bit fields. */
    constexpr std::uint64_t MAX_TORCH_ARCHIVE_BYTES = std::uint64_t(2) << 30;

    /** Checks the LibTorch archive at @p path. @p what names the kind of input in messages ("model file",
     *  "checkpoint"). Throws avin::InputError(path, entry, problem) on the first problem found. */
    void checkTorchArchive(const std::string &path, const std::string &what);

    /** Reads @p path once (refusing non-regular and oversized files), checks the bytes, and returns
     *  them: hand them to torch::serialize::InputArchive::load_from(data, size) so that LibTorch
     *  parses exactly the bytes that were checked. */
    std::string readCheckedTorchArchive(const std::string &path, const std::string &what);

    /** The same checks on bytes in memory (tests, fuzzing); @p source names them in messages. */
    void checkTorchArchiveBytes(const std::string &source, std::string_view bytes,
                                const std::string &what = "LibTorch archive");

    /** CRC-32 (ISO-HDLC, as in zip) of @p bytes. */
    std::uint32_t crc32(std::string_view bytes);
}  // namespace avin::learning
