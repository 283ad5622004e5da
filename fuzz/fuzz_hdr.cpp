// libFuzzer target: Radiance .hdr bytes (parse_hdr, as environment images are read).
#include <pelt/io/hdr.h>

#include "fuzz.h"

PELT_FUZZ_TARGET_CEILING(size_t(4) << 20, pelt::parse_hdr(bytes, "fuzz.hdr"))
