// libFuzzer target: PNG, JPEG and OpenEXR bytes (decode_image, as zip entries are decoded).
#include <pelt/io/image_io.h>

#include "fuzz.h"

PELT_FUZZ_TARGET_CEILING(size_t(4) << 20, pelt::decode_image(bytes, "fuzz.img"))
