/* tests/fuzz/fuzz_ply.c -- libFuzzer harness for the PLY reader, in glTF's frame and as Z up: a returned mesh
 * must pass ltc_mesh_validate and both frames must agree on the counts. */
#include "fuzz_common.h"
#include "ltcir/plugin_ply.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    ltc_load_options opt;
    ltc_error err = {LTC_OK, ""};
    ltc_mesh m;
    ltc_arena *arena = ltc_fuzz_arena();
    ltc_status s0, s1;
    uint32_t v0 = 0, i0 = 0;
    ltc_fuzz_options(&opt);
    s0 = ltc_ply_load_memory(data, size, "fuzz.ply", &opt, arena, &m, &err);
    ltc_fuzz_check_status(s0, &err);
    if (s0 == LTC_OK) {
        ltc_fuzz_check_mesh(&m);
        v0 = m.vertex_count, i0 = m.index_count;
    }
    opt.flags = LTC_LOAD_MESH_Z_UP;
    s1 = ltc_ply_load_memory(data, size, "fuzz.ply", &opt, arena, &m, &err);
    ltc_fuzz_check_status(s1, &err);
    LTC_FUZZ_ASSERT(s0 == s1);
    if (s1 == LTC_OK) {
        ltc_fuzz_check_mesh(&m);
        LTC_FUZZ_ASSERT(m.vertex_count == v0 && m.index_count == i0);
    }
    return 0;
}
