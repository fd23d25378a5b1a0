# The lcv library: one folder per pipeline stage (docs/architecture.md). Dependencies point one way:
# core <- geometry <- pose graph / vision / place recognition / guided sampling <- pipeline.
set(LCV_INSTALLED_TARGETS "" CACHE INTERNAL "")

# lcv_add_module(<name> SOURCES ... [DEPENDS ...]): a static library lcv_<name> (alias lcv::<name>)
# Called from lib/<name>/CMakeLists.txt. Public headers live in lib/<name>/include/lcv/<name>/ and are
# included as "lcv/<name>/<file>.hpp"; sources in lib/<name>/src/.
function(lcv_add_module name)
  cmake_parse_arguments(arg "" "" "SOURCES;PUBLIC_DEPENDS;PRIVATE_DEPENDS" ${ARGN})
  set(target lcv_${name})
  add_library(${target} STATIC ${arg_SOURCES})
  lcv_library_defaults(${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PUBLIC ${arg_PUBLIC_DEPENDS} PRIVATE ${arg_PRIVATE_DEPENDS})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/lcv/${name}
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lcv FILES_MATCHING PATTERN "*.hpp")
  set(LCV_INSTALLED_TARGETS ${LCV_INSTALLED_TARGETS} ${target} CACHE INTERNAL "")
endfunction()

# The modules (LCV_MODULES, top-level CMakeLists.txt), in dependency order. Each folder's
# CMakeLists.txt calls lcv_add_module.
set(lcv_built_modules "")
foreach(module IN LISTS LCV_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
    list(APPEND lcv_built_modules lcv_${module})
  endif()
endforeach()

# lcv::lcv: the whole library.
add_library(lcv_lcv INTERFACE)
set_target_properties(lcv_lcv PROPERTIES EXPORT_NAME lcv)
add_library(lcv::lcv ALIAS lcv_lcv)
target_link_libraries(lcv_lcv INTERFACE ${lcv_built_modules})
set(LCV_INSTALLED_TARGETS ${LCV_INSTALLED_TARGETS} lcv_lcv CACHE INTERNAL "")
