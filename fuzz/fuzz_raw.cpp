// Raw volumes: the first 12 bytes of the input are the options (what --raw-* would say), the
// rest is the file. Dims are 16-bit each, so both sane sizes and check_dims' overflow guard
// are reachable.
#include <cstring>

#include "fuzz_support.h"
#include "volume/raw_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    constexpr std::size_t kOptions = 12;
    if (size < kOptions) return 0;
    voltex::RawOptions o;
    for (int i = 0; i < 3; ++i) o.dims[i] = int64_t(data[2 * i]) | int64_t(data[2 * i + 1]) << 8;
    const voltex::VoxelType types[] = {voltex::VoxelType::U8, voltex::VoxelType::I16, voltex::VoxelType::U16,
                                       voltex::VoxelType::F32, voltex::VoxelType::I8};
    o.type = types[data[6] % 5];
    o.big_endian = data[7] & 1;
    const bool gzip = data[7] & 2;
    o.offset = uint64_t(data[8]) | uint64_t(data[9]) << 8;
    o.spacing = {1.0 + data[10] % 4, 1.0, data[11] == 0 ? 0.0 : 1.0};  // 0: an invalid spacing
    const std::string path = voltex::fuzz::scratch_file(gzip ? "input.raw.gz" : "input.raw",
                                                        data + kOptions, size - kOptions);
    voltex::fuzz::only_voltex_errors([&] { voltex::read_raw(path, o); });
    return 0;
}
