// consumer SCENE.json OUT.png: renders a scene, small, with the CPU backend, through the installed
// pelt library, and prints the micropolygon count. Bad input: "consumer: error: ..." and exit 2.
#include <pelt/core/error.h>
#include <pelt/io/image_io.h>
#include <pelt/scene/cpu_renderer.h>
#include <pelt/scene/scene.h>
#include <pelt/scene/scene_desc.h>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: consumer SCENE.json OUT.png\n");
    return 2;
  }
  try {
    const pelt::SceneDesc desc =
        pelt::parse_scene(argv[1], {"image.width=96", "image.height=96", "sampling.count=2000"});
    const pelt::Scene scene(desc);
    pelt::CpuRenderer renderer(scene);
    const pelt::Frame frame = renderer.render(scene.camera());
    pelt::write_image(argv[2], frame.final);
    std::printf("consumer: %zu micropolygons, %dx%d\n", frame.micropolygons, frame.final.width(),
                frame.final.height());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: error: %s\n", e.what());
    return 2;
  }
  return 0;
}
