# libFuzzer targets for the image readers. Core (the readers and the header scan) is
# instrumented; OpenEXR and libpng are Debian's builds: not instrumented, but ASan still sees
# their heap use.
apparatus_fuzz_instrument(apparatus_core)
apparatus_fuzz_target(fuzz_exr LIBS apparatus::core)
apparatus_fuzz_target(fuzz_png LIBS apparatus::core)
