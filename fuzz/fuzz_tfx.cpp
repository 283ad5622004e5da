// libFuzzer target: TressFX .tfx strand files.
#include <pelt/material/tfx.h>

#include "fuzz.h"

PELT_FUZZ_TARGET(pelt::parse_tfx(bytes, "fuzz.tfx"))
