# File-format plugins (each its own static library behind include/ltcir/plugin.h). Filled in by the
# plugins work (issue: OpenEXR, glTF, Draco, dataset reader).
