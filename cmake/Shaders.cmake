# Build-time GLSL -> SPIR-V headers (style: shaders are compiled into the
# binary, never loaded from a path at run time).
#
#   thinvol_add_shaders(<target> SOURCES a.vert b.frag ... DEPENDS common.glsl ...)
#
# compiles each source with glslangValidator into
# ${CMAKE_BINARY_DIR}/shaders/<name>.h defining `const uint32_t <symbol>[]`,
# <symbol> = the file name with '.' replaced by '_' plus "_spv"
# (thin.frag -> thin_frag_spv), and adds that folder to <target>'s include
# path. DEPENDS lists the files the sources #include, so editing one rebuilds.
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

function(thinvol_add_shaders target)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPENDS" ${ARGN})
  set(out_dir ${CMAKE_BINARY_DIR}/shaders)
  file(MAKE_DIRECTORY ${out_dir})
  set(headers)
  foreach(src IN LISTS ARG_SOURCES)
    get_filename_component(abs ${src} ABSOLUTE)
    get_filename_component(name ${src} NAME)
    get_filename_component(src_dir ${abs} DIRECTORY)
    string(REPLACE "." "_" symbol ${name})
    set(symbol ${symbol}_spv)
    set(header ${out_dir}/${name}.h)
    add_custom_command(
      OUTPUT ${header}
      COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.2 -I${src_dir} --vn ${symbol}
              -o ${header} ${abs}
      DEPENDS ${abs} ${ARG_DEPENDS}
      COMMENT "glslang: ${name} -> shaders/${name}.h"
      VERBATIM)
    list(APPEND headers ${header})
  endforeach()
  add_custom_target(${target}_shaders DEPENDS ${headers})
  add_dependencies(${target} ${target}_shaders)
  target_include_directories(${target} PRIVATE ${out_dir})
endfunction()
