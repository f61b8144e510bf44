# kage-view: the node viewer. The view-model (model/) has no window and no ImGui, so its tests
# run anywhere; the app (app/) draws it with Dear ImGui on GLFW and OpenGL 3.
find_package(Threads REQUIRED)

add_library(kage_viewmodel STATIC
  model/document.cpp
  model/render_worker.cpp
  model/script.cpp
  model/shadow_controls.cpp
  model/view_region.cpp
)
target_include_directories(kage_viewmodel PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(kage_viewmodel PUBLIC kage_engine glm::glm Threads::Threads PRIVATE nlohmann_json::nlohmann_json)
target_compile_options(kage_viewmodel PRIVATE -Wall -Wextra)

# Debian's libimgui-dev is a static library (pkg-config imgui) with its platform and renderer
# backends shipped as source among its examples; the app compiles the two it uses.
pkg_check_modules(imgui REQUIRED IMPORTED_TARGET imgui)
pkg_check_modules(glfw3 REQUIRED IMPORTED_TARGET glfw3)
find_package(OpenGL REQUIRED COMPONENTS OpenGL)
find_path(KAGE_IMGUI_BACKENDS imgui_impl_glfw.cpp
  PATHS /usr/share/doc/libimgui-dev/examples/backends
  DOC "folder holding Dear ImGui's imgui_impl_glfw.cpp and imgui_impl_opengl3.cpp (libimgui-dev's examples)")
if(NOT KAGE_IMGUI_BACKENDS)
  message(FATAL_ERROR "kage-view: Dear ImGui's backend sources (imgui_impl_glfw.cpp) not found: install libimgui-dev "
                      "(scripts/setup.sh), or set KAGE_IMGUI_BACKENDS to the folder holding them")
endif()
add_library(kage_imgui_backends STATIC
  ${KAGE_IMGUI_BACKENDS}/imgui_impl_glfw.cpp
  ${KAGE_IMGUI_BACKENDS}/imgui_impl_opengl3.cpp
)
target_include_directories(kage_imgui_backends PUBLIC /usr/include/imgui/backends)
target_link_libraries(kage_imgui_backends PUBLIC PkgConfig::imgui PkgConfig::glfw3 OpenGL::GL ${CMAKE_DL_LIBS})
if(KAGE_SANITIZE)
  # Dear ImGui 1.86's OpenGL loader fills its 54 function pointers through a 53-element array in
  # a union (imgui_impl_opengl3_loader.h, load_procs): within the union's storage, but out of the
  # array's bounds, which UBSan stops at. Third-party code; the rest of its checks stay on.
  target_compile_options(kage_imgui_backends PRIVATE -fno-sanitize=bounds)
endif()

add_executable(kage-view
  app/main.cpp
  app/node_editor.cpp
  app/params_panel.cpp
  app/viewer_panel.cpp
  app/view_app.cpp
)
target_link_libraries(kage-view PRIVATE kage_viewmodel kage_imgui_backends CLI11::CLI11 PkgConfig::OpenImageIO nlohmann_json::nlohmann_json TBB::tbb)
target_compile_options(kage-view PRIVATE -Wall -Wextra)
