/* tests/fuzz/fuzz_draco.c -- libFuzzer harness for the Draco decoder wrapper (.drc / glTF Draco buffers),
 * by type and by attribute id. */
#include "fuzz_common.h"
#include "ltcir/plugin_draco.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    ltc_load_options opt;
    ltc_error err = {LTC_OK, ""};
    ltc_mesh mesh;
    ltc_draco_result r;
    ltc_draco_request req = {0, 1, 2, 0};
    ltc_arena *arena = ltc_fuzz_arena();
    ltc_status s;
    uint32_t i;
    ltc_fuzz_options(&opt);
    s = ltc_draco_load_mesh(data, size, &opt, arena, &mesh, &err);
    ltc_fuzz_check_status(s, &err);
    if (s == LTC_OK)
        ltc_fuzz_check_mesh(&mesh);
    s = ltc_draco_decode(data, size, &req, &opt.limits, arena, &r, &err);
    ltc_fuzz_check_status(s, &err);
    if (s == LTC_OK)
        for (i = 0; i < r.index_count; i++)
            LTC_FUZZ_ASSERT(r.indices[i] < r.point_count);
    return 0;
}
