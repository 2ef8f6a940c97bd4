# libFuzzer targets for the protocol parser and the expression parser, both instrumented.
apparatus_fuzz_instrument(apparatus_protocols)
apparatus_fuzz_target(fuzz_protocol LIBS apparatus::protocols)
apparatus_fuzz_target(fuzz_expression LIBS apparatus::protocols)
