# lcv::place_recognition — the retrieval stage (MISSION.md step 3): a hierarchical vocabulary tree
# over 256-bit binary descriptors (k-majority clustering, idf weights), its versioned binary file
# format, TF-IDF bag-of-words vectors and a fixed-capacity inverted-index database with L1 scoring.
# Depends on lcv::core and lcv::features (Descriptor256). The default vocabulary trained by
# lcv_train_vocabulary ships in data/ (docs/place_recognition.md says on which images and how).
lcv_add_module(place_recognition
  SOURCES
    src/bow_vector.cpp
    src/database.cpp
    src/vocabulary.cpp
    src/vocabulary_file.cpp
  PUBLIC_DEPENDS
    lcv::core
    lcv::features)
# Same floating-point results on x86-64 and aarch64: no fused multiply-add contraction.
target_compile_options(lcv_place_recognition PRIVATE -ffp-contract=off)

# The vocabularies shipped with lcv, trained on the EuRoC excerpts (docs/place_recognition.md):
# the default one on the own ORB's descriptors (features.extractor: own, the default), and one on
# cv::ORB's descriptors for features.extractor: opencv. A vocabulary only fits the descriptors it
# was trained on.
set(LCV_DEFAULT_VOCABULARY ${CMAKE_CURRENT_SOURCE_DIR}/data/euroc_own_k10_l4.lcvvoc
    CACHE INTERNAL "The vocabulary shipped with lcv for the own ORB (the default extractor)")
set(LCV_OPENCV_VOCABULARY ${CMAKE_CURRENT_SOURCE_DIR}/data/euroc_k10_l4.lcvvoc
    CACHE INTERNAL "The vocabulary shipped with lcv for features.extractor: opencv")
install(FILES ${LCV_DEFAULT_VOCABULARY} ${LCV_OPENCV_VOCABULARY}
        DESTINATION ${CMAKE_INSTALL_DATADIR}/lcv OPTIONAL)
