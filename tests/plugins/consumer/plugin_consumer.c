/* plugin_consumer FILE... -- loads each file with every installed plugin and prints its kind and size. */
#include <stdio.h>
#include <stdlib.h>

#include <ltcir/plugin_all.h>
#include <ltcir/plugin_file.h>

int main(int argc, char **argv)
{
    ltc_registry reg;
    ltc_error err = {LTC_OK, ""};
    size_t bytes = (size_t)256 << 20;
    void *mem = malloc(bytes);
    int i, bad = 0;
    ltc_registry_init(&reg);
    if (!mem || ltc_plugins_register_all(&reg, &err) != LTC_OK)
        return 1;
    for (i = 1; i < argc; i++) {
        ltc_arena a;
        ltc_asset as;
        ltc_arena_init(&a, mem, bytes);
        if (ltc_load_file(&reg, argv[i], NULL, &a, &as, &err) != LTC_OK) {
            fprintf(stderr, "%s\n", err.message);
            bad = 1;
            continue;
        }
        printf("%s %s %u\n", argv[i], as.format,
               as.kind == LTC_ASSET_IMAGE ? as.image.width
                                          : as.kind == LTC_ASSET_MESH ? as.mesh.vertex_count : as.dataset.frame_count);
    }
    free(mem);
    return bad;
}
