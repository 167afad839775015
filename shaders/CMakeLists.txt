# Shader sources: the RISpec standard shaders, an occlusion environment light
# and the SH bake / relight / light trio (plugin "shadeop_sh"). They are
# compiled with shsl into ${PROJECT_BINARY_DIR}/shaders (next to
# shadeop_sh.so, so that directory works as the shader search path) once the
# compiler is part of the build; until then nothing here is built.
file(GLOB shl_shader_sources ${CMAKE_CURRENT_SOURCE_DIR}/*.sl)
install(FILES ${shl_shader_sources} DESTINATION ${CMAKE_INSTALL_DATADIR}/shlight/shaders)

if(TARGET shsl)
  set(shl_shader_outputs)
  foreach(src IN LISTS shl_shader_sources)
    get_filename_component(name ${src} NAME_WE)
    set(out ${PROJECT_BINARY_DIR}/shaders/${name}.slx)
    # -P: plugin prototypes (shadeop_sh) are read at compile time.
    set(plugin_deps)
    if(TARGET shadeop_sh)
      set(plugin_deps shadeop_sh)
    endif()
    add_custom_command(OUTPUT ${out}
      COMMAND shsl ${src} -o ${out} -I ${CMAKE_CURRENT_SOURCE_DIR} -P ${PROJECT_BINARY_DIR}/shaders
      DEPENDS shsl ${src} ${plugin_deps}
      COMMENT "shsl ${name}.sl"
      VERBATIM)
    list(APPEND shl_shader_outputs ${out})
  endforeach()
  add_custom_target(shaders ALL DEPENDS ${shl_shader_outputs})
  install(FILES ${shl_shader_outputs} DESTINATION ${CMAKE_INSTALL_LIBDIR}/shlight/shaders)
endif()
