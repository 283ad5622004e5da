// libFuzzer target: TressFX .tfx strand files.
#include <pelt/strands/tfx.h>

#include "fuzz.h"

PELT_FUZZ_TARGET(pelt::parse_tfx(bytes, "fuzz.tfx"))
