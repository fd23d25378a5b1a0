# lcv_train_vocabulary: ORB features of folders of PGM images (or a list file) -> vocabulary tree
# (k-majority, idf) -> .lcvvoc file. Deterministic given the seed.
add_executable(lcv_train_vocabulary main.cpp)
target_link_libraries(lcv_train_vocabulary PRIVATE lcv::place_recognition lcv::capture lcv::port
                                                   lcv_compile_options)

# Cross-target determinism of the training (issue 15, docs/determinism.md): a small vocabulary of
# the own ORB's descriptors of the 8 euroc_loop_pairs images must be byte-identical on every
# target (its FNV-1a digest against tests/golden/vocabulary_own_k10_l3.txt). Label `golden`, in
# the default test command; skipped without the shared data. Regenerate:
#   LCV_WRITE_GOLDEN=1 build/host/bin/lcv_train_vocabulary <the arguments below>
if(LCV_BUILD_TESTS AND EXISTS "${LCV_DATA_DIR}/images/euroc_loop_pairs")
  add_test(NAME lcv_train_vocabulary_golden
           COMMAND lcv_train_vocabulary --output ${CMAKE_CURRENT_BINARY_DIR}/golden_own.lcvvoc
                   --branching 10 --depth 3 --seed 1 --extractor own
                   --golden ${PROJECT_SOURCE_DIR}/tests/golden/vocabulary_own_k10_l3.txt
                   ${LCV_DATA_DIR}/images/euroc_loop_pairs)
  set_tests_properties(lcv_train_vocabulary_golden PROPERTIES LABELS "golden" TIMEOUT 600)
endif()
