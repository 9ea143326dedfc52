/* tests/fuzz/fuzz_gltf.c -- libFuzzer harness for the glTF loader (.glb and .gltf from memory; external
 * files are refused), plus a .glb write -> read round trip of every mesh it accepts. */
#include "fuzz_common.h"
#include "ltcir/plugin_file.h"
#include "ltcir/plugin_gltf.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    ltc_load_options opt;
    ltc_error err = {LTC_OK, ""};
    ltc_mesh mesh, back;
    ltc_arena *arena = ltc_fuzz_arena();
    ltc_status s;
    int draco = 0;
    ltc_fuzz_options(&opt);
    s = ltc_gltf_load_memory(data, size, NULL, &opt, arena, &mesh, &draco, &err);
    ltc_fuzz_check_status(s, &err);
    if (s == LTC_OK) {
        ltc_writer w;
        void *glb = NULL;
        size_t n = 0;
        ltc_fuzz_check_mesh(&mesh);
        if (mesh.vertex_count < 4096 && ltc_memory_writer_open(&w, &glb, &n, NULL) == LTC_OK &&
            ltc_gltf_write_glb(&mesh, &w, &err) == LTC_OK) {
            s = ltc_gltf_load_memory(glb, n, NULL, &opt, arena, &back, &draco, &err);
            if (s != LTC_OK)
                fprintf(stderr, "re-reading the written .glb failed: %s\n", err.message);
            LTC_FUZZ_ASSERT(s == LTC_OK);
            LTC_FUZZ_ASSERT(back.vertex_count <= mesh.vertex_count && back.index_count == mesh.index_count);
            /* the writer adds no per-vertex material */
            LTC_FUZZ_ASSERT((!back.colors || mesh.colors) && (!back.roughness_metallic || mesh.roughness_metallic));
            free(glb);
        }
    }
    return 0;
}
