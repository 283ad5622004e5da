# scene: the scene file (SceneDesc and its parser), the built Scene both backends render, and the
# frame-renderer interface with the CPU backend.
pelt_module(scene pelt_render)
# The checkout's path is compiled into the one file that looks for the default scene (and into the
# tests), not into every object: the other objects stay identical between clones, so ccache (with
# CCACHE_BASEDIR) shares them across worktrees and fresh clones.
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/scene/scene_file.cpp PROPERTIES COMPILE_DEFINITIONS
                            PELT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
