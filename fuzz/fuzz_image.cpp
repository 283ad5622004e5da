// libFuzzer target: PNG, JPEG and OpenEXR bytes (decode_image, as zip entries are decoded).
#include <pelt/io/image_io.h>

#include "fuzz.h"

PELT_FUZZ_TARGET(pelt::decode_image(bytes, "fuzz.img"))
