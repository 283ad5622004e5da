#include <pelt/gl/gl_renderer.h>

#include <pelt/core/error.h>
#include <pelt/core/memory.h>
#include <pelt/gl/tables.h>
#include <pelt/render/shadow_map.h>

#include "programs.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>

namespace pelt::gl {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Storage-buffer and texture bindings shared with the GLSL sources.
enum SsboBinding : GLuint {
  kPoints = 0,
  kMicros = 1,
  kViews = 2,
  kByTheta = 3,
  kBtf = 4,
  kHemi = 5,
  kLights = 6,
  kEnvResponse = 7,
  kRoots = 8,
  kShadowDepth = 9,
};

constexpr int kMaxLayers = int(kMaxThresholds);  // one layer per threshold

Texture make_2d(GLenum format, int w, int h) {
  Texture t = make_texture(GL_TEXTURE_2D);
  glTextureStorage2D(t.id(), 1, format, w, h);
  glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTextureParameteri(t.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTextureParameteri(t.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return t;
}

Texture make_array(GLenum format, int w, int h, int layers) {
  Texture t = make_texture(GL_TEXTURE_2D_ARRAY);
  glTextureStorage3D(t.id(), 1, format, w, h, layers);
  glTextureParameteri(t.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTextureParameteri(t.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  return t;
}

Framebuffer color_fbo(const Texture& color, const Texture* depth, const char* what) {
  Framebuffer f = make_framebuffer();
  glNamedFramebufferTexture(f.id(), GL_COLOR_ATTACHMENT0, color.id(), 0);
  if (depth) glNamedFramebufferTexture(f.id(), GL_DEPTH_ATTACHMENT, depth->id(), 0);
  const GLenum s = glCheckNamedFramebufferStatus(f.id(), GL_DRAW_FRAMEBUFFER);
  if (s != GL_FRAMEBUFFER_COMPLETE) throw GlError(std::string(what) + ": framebuffer incomplete");
  return f;
}

// Image (rows top-down, `channels` of the RGBA texels) from a GL RGBA32F texture (rows bottom-up).
Image read_texture(GLuint tex, int w, int h, int channels) {
  std::vector<float> px(size_t(w) * h * 4);
  glGetTextureImage(tex, 0, GL_RGBA, GL_FLOAT, GLsizei(px.size() * sizeof(float)), px.data());
  check_gl("reading back a layer");
  Image out(w, h, channels);
  for (int y = 0; y < h; ++y) {
    const float* row = px.data() + size_t(h - 1 - y) * w * 4;
    for (int x = 0; x < w; ++x) {
      float* o = out.pixel(x, y);
      const float* s = row + size_t(x) * 4;
      if (channels == 2) {
        o[0] = s[0], o[1] = s[3];  // gray + coverage
      } else {
        for (int c = 0; c < channels; ++c) o[c] = s[c];
      }
    }
  }
  return out;
}

void set_camera(const Program& p, const Camera& cam) {
  glProgramUniformMatrix4fv(p.id(), p.uniform("u_view_proj"), 1, GL_FALSE, &cam.view_proj[0][0]);
  glProgramUniform3f(p.id(), p.uniform("u_eye"), cam.eye.x, cam.eye.y, cam.eye.z);
  glProgramUniform3f(p.id(), p.uniform("u_forward"), cam.forward.x, cam.forward.y, cam.forward.z);
  glProgramUniform3f(p.id(), p.uniform("u_right"), cam.right.x, cam.right.y, cam.right.z);
  glProgramUniform1i(p.id(), p.uniform("u_ortho"), cam.orthographic() ? 1 : 0);
  glProgramUniform2i(p.id(), p.uniform("u_size"), cam.width, cam.height);
  glProgramUniform1f(p.id(), p.uniform("u_near"), cam.near_plane);
  glProgramUniform1f(p.id(), p.uniform("u_far"), cam.far_plane);
  glProgramUniform1f(p.id(), p.uniform("u_tan_half_fov"), std::tan(0.5f * cam.fov_y));
  glProgramUniform1f(p.id(), p.uniform("u_ortho_height"), cam.ortho_height);
}

// One mesh on the GPU: vertex attributes and triangles.
struct GpuMesh {
  VertexArray vao;
  Buffer positions, normals, x_axes, uvs, bounce_lift, indices;
  GLsizei index_count = 0;

  void upload(const SurfaceGeometry& g, bool shading_attributes) {
    vao = make_vertex_array();
    positions = make_buffer(), indices = make_buffer();
    buffer_data(positions, g.positions);
    buffer_data(indices, g.triangles);
    index_count = GLsizei(g.triangles.size() * 3);
    auto attrib = [&](GLuint loc, const Buffer& b, int comps, GLsizei stride) {
      glVertexArrayVertexBuffer(vao.id(), loc, b.id(), 0, stride);
      glVertexArrayAttribFormat(vao.id(), loc, comps, GL_FLOAT, GL_FALSE, 0);
      glVertexArrayAttribBinding(vao.id(), loc, loc);
      glEnableVertexArrayAttrib(vao.id(), loc);
    };
    attrib(0, positions, 3, sizeof(Vec3));
    if (shading_attributes) {
      normals = make_buffer(), x_axes = make_buffer();
      buffer_data(normals, g.normals);
      buffer_data(x_axes, g.x_axes);
      attrib(1, normals, 3, sizeof(Vec3));
      attrib(2, x_axes, 3, sizeof(Vec3));
      if (g.uvs.size() == g.positions.size() && !g.uvs.empty()) {
        uvs = make_buffer();
        buffer_data(uvs, g.uvs);
        attrib(3, uvs, 2, sizeof(Vec2));
      }
      // Without uvs attribute 3 is disabled and reads the default (0, 0).
      // The bounce and the horizon lift, zeros where the mesh has none (a disabled attribute would
      // read (0, 0, 0, 1): a lift of one radian).
      const size_t n = g.positions.size();
      std::vector<Vec4> bl(n, Vec4(0));
      for (size_t i = 0; i < n; ++i)
        bl[i] = Vec4(g.bounce.size() == n ? g.bounce[i] : Vec3(0),
                     g.horizon_lift.size() == n ? g.horizon_lift[i] : 0.0f);
      bounce_lift = make_buffer();
      buffer_data(bounce_lift, bl);
      attrib(4, bounce_lift, 4, sizeof(Vec4));
    }
    glVertexArrayElementBuffer(vao.id(), indices.id());
    check_gl("uploading a mesh");
  }
  void draw(GLsizei instances = 1) const {
    glBindVertexArray(vao.id());
    glDrawElementsInstanced(GL_TRIANGLES, index_count, GL_UNSIGNED_INT, nullptr, instances);
  }
};

}  // namespace

struct GlRenderer::Impl {
  Shading shading = Shading::White;
  Programs prog;
  GpuMesh surface, body;
  VertexArray empty_vao;
  Buffer points, micros, views, by_theta, roots, btf, hemi, lights, counters, env_response, shadow_depth;
  const BtfEnvResponse* env_response_uploaded = nullptr;
  std::vector<const ShadowMap*> shadows_uploaded;  // the maps in shadow_depth, in light order
  std::vector<uint64_t> furs_uploaded;             // their fur maps' revisions
  void upload_lights(const GlScene& s);
  Texture env_map;  // the environment's prefiltered map (texture unit 3)
  size_t point_count = 0;
  BtfTables tables;
  Texture unit_images;
  int unit_levels = 0;

  // Per-size targets.
  int width = 0, height = 0, layers = 0;
  Texture surface_color, surface_depth, layer_color, layer_depth, pattern, fill, final_color;
  Framebuffer surface_fbo, layers_fbo, pattern_fbo, fill_fbo, final_fbo;
  // LocalMean's blocks (one texel each), made for the block count in use, and the pattern over
  // its local mean (pattern_norm; local_used: this frame's pattern layer is it).
  Texture local_blocks, pattern_norm;
  Framebuffer local_fbo, pattern_norm_fbo;
  int local_w = 0, local_h = 0;
  bool local_used = false;
  void local_mean(const Camera& cam, const GlScene& s);
  const Texture& pattern_layer() const { return local_used ? pattern_norm : pattern; }
  std::vector<Framebuffer> layer_fbo;  // one per layer, for the K-call mode

  void resize(int w, int h, int k) {
    if (w == width && h == height && k == layers) return;
    width = w, height = h, layers = k;
    surface_color = make_2d(GL_RGBA32F, w, h);
    surface_depth = make_2d(GL_DEPTH_COMPONENT32F, w, h);
    surface_fbo = color_fbo(surface_color, &surface_depth, "surface pass");
    layer_color = make_array(GL_RGBA32F, w, h, k);
    layer_depth = make_array(GL_DEPTH_COMPONENT32F, w, h, k);
    layers_fbo = color_fbo(layer_color, &layer_depth, "pattern layers");
    layer_fbo.clear();
    for (int i = 0; i < k; ++i) {
      Framebuffer f = make_framebuffer();
      glNamedFramebufferTextureLayer(f.id(), GL_COLOR_ATTACHMENT0, layer_color.id(), 0, i);
      glNamedFramebufferTextureLayer(f.id(), GL_DEPTH_ATTACHMENT, layer_depth.id(), 0, i);
      if (glCheckNamedFramebufferStatus(f.id(), GL_DRAW_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw GlError("pattern layer: framebuffer incomplete");
      layer_fbo.push_back(std::move(f));
    }
    pattern = make_2d(GL_RGBA32F, w, h);
    pattern_fbo = color_fbo(pattern, nullptr, "pattern resolve");
    fill = make_2d(GL_RGBA32F, w, h);
    fill_fbo = color_fbo(fill, nullptr, "surface fill");
    pattern_norm = make_2d(GL_RGBA32F, w, h);
    pattern_norm_fbo = color_fbo(pattern_norm, nullptr, "pattern over its local mean");
    final_color = make_2d(GL_RGBA32F, w, h);
    final_fbo = color_fbo(final_color, nullptr, "composite");
    check_gl("allocating the frame's targets");
  }

  void fullscreen(const Program& p) const {
    p.use();
    glBindVertexArray(empty_vao.id());
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }

  // The stages of a frame (GlRenderer::draw), in order.
  void bind_frame(const GlScene& s, const Camera& cam);
  void surface_pass(const GlScene& s, const Camera& cam);
  void depth_prepass(const GlScene& s, const Camera& cam, bool layered, bool draw_body);
  void build_micropolygons(const GlScene& s, const Camera& cam);
  void pattern_pass(const GlScene& s, const Camera& cam, bool layered);
  void composite(const GlScene& s, const Camera& cam, bool has_unit);
  // The lights and the BTF, for the programs that shade.
  void shading_uniforms(const GlScene& s, const Program& p) const {
    glProgramUniform1i(p.id(), p.uniform("u_light_count"), GLint(s.lights.size()));
    glProgramUniform1f(p.id(), p.uniform("u_exposure"), s.exposure);
    if (s.btf) set_btf_uniforms(p, *s.btf, tables, s.uv_scale);
    if (s.btf) glProgramUniform1i(p.id(), p.uniform("u_env_response"), s.env_response ? 1 : 0);
    if (s.btf || !s.unit) {  // the programs that light (BTF, Lambert) read the environment
      const bool env = s.environment && (!s.btf || s.env_response);
      glProgramUniform1i(p.id(), p.uniform("u_env"), env ? 1 : 0);
      if (env) {
        const Environment& e = *s.environment;
        glProgramUniform3f(p.id(), p.uniform("u_env_up"), e.up().x, e.up().y, e.up().z);
        glProgramUniform3f(p.id(), p.uniform("u_env_forward"), e.forward().x, e.forward().y, e.forward().z);
        glProgramUniform3f(p.id(), p.uniform("u_env_right"), e.right().x, e.right().y, e.right().z);
      }
    }
  }
};

namespace {
constexpr float kClearColor[4] = {0, 0, 0, 0};
constexpr float kClearDepth = 1.0f;
}  // namespace

// The lights (a few, uploaded every frame: the viewer moves them) in shading.glsl's Light
// layout, and their shadow maps' depths (uploaded when the maps change: they are the Scene's,
// rebuilt only when a light moves).
void GlRenderer::Impl::upload_lights(const GlScene& s) {
  std::vector<const ShadowMap*> maps;
  std::vector<uint64_t> furs;
  for (const Light& l : s.lights)
    maps.push_back(l.shadow), furs.push_back(l.shadow ? l.shadow->fur_revision() : 0);
  // The fur maps' texels follow all the depths in the same buffer.
  int fur_base = 0;
  for (const ShadowMap* m : maps)
    if (m) fur_base += m->depth().width() * m->depth().height();
  std::vector<float> data;
  int base = 0;
  for (const Light& l : s.lights) {
    data.insert(data.end(),
                {l.direction.x, l.direction.y, l.direction.z, l.type == LightType::Point ? 1.0f : 0.0f,
                 l.position.x, l.position.y, l.position.z, 1.0f, l.color.x, l.color.y, l.color.z, 0.0f});
    const ShadowMap* m = l.shadow;
    const int32_t ints[4] = {m ? base : -1, m ? m->depth().width() : 0, 0, 0};
    for (const int32_t i : ints) data.push_back(std::bit_cast<float>(i));
    const Camera& c = m ? m->camera() : Camera{};
    const float* vp = &c.view_proj[0][0];
    data.insert(data.end(), vp, vp + 16);
    const ShadowParams sp = m ? m->params() : ShadowParams{};
    data.insert(data.end(), {c.eye.x, c.eye.y, c.eye.z, c.orthographic() ? 1.0f : 0.0f, c.forward.x,
                             c.forward.y, c.forward.z, m ? m->texel_scale() : 0.0f, sp.filter_texels, sp.bias,
                             sp.normal_offset, sp.lift});
    if (m) base += m->depth().width() * m->depth().height();
    const FurOpacityMap* f = m ? m->fur() : nullptr;
    const int32_t fur_ints[4] = {f ? fur_base : -1, f ? f->size() : 0, 0, 0};
    for (const int32_t i : fur_ints) data.push_back(std::bit_cast<float>(i));
    const float h = f ? f->height() : 0.0f;
    data.insert(data.end(),
                {FurOpacityMap::kLayerEnd[0] * h, FurOpacityMap::kLayerEnd[1] * h,
                 FurOpacityMap::kLayerEnd[2] * h, f ? f->texel_scale() : 0.0f, h, FurOpacityMap::kSlopeTexels,
                 FurOpacityMap::kMinCos, FurOpacityMap::kMinHalfWidth * h});
    if (f) fur_base += 8 * f->size() * f->size();
  }
  buffer_data(lights, data);
  if (maps != shadows_uploaded || furs != furs_uploaded) {
    std::vector<float> depths;
    depths.reserve(size_t(fur_base));
    for (const ShadowMap* m : maps)
      if (m) depths.insert(depths.end(), m->depth().data().begin(), m->depth().data().end());
    for (const ShadowMap* m : maps)
      if (m && m->fur())
        for (const Vec4& t : m->fur()->texels()) depths.insert(depths.end(), {t.x, t.y, t.z, t.w});
    if (depths.empty()) depths.push_back(0.0f);  // a buffer with storage, bound but unread
    buffer_data(shadow_depth, depths);
    shadows_uploaded = maps, furs_uploaded = furs;
  }
}

// The storage buffers bound,
// the fixed state every stage starts from.
void GlRenderer::Impl::bind_frame(const GlScene& s, const Camera& cam) {
  upload_lights(s);
  // The environment's map (small: uploaded every frame, as the lights) and the BTF's response to
  // it (once per response).
  if (s.environment) {
    std::vector<float> rgba;
    const std::vector<float>& rgb = s.environment->map();
    for (size_t i = 0; i + 2 < rgb.size(); i += 3)
      rgba.insert(rgba.end(), {rgb[i], rgb[i + 1], rgb[i + 2], 1.0f});
    glTextureSubImage2D(env_map.id(), 0, 0, 0, Environment::kMapWidth, Environment::kMapHeight, GL_RGBA,
                        GL_FLOAT, rgba.data());
  }
  if (s.env_response && s.env_response != env_response_uploaded) {
    buffer_data(env_response, s.env_response->data());
    env_response_uploaded = s.env_response;
  }
  glBindTextureUnit(3, env_map.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kPoints, points.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kMicros, micros.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kViews, views.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kByTheta, by_theta.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kRoots, roots.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kBtf, btf.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kHemi, hemi.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kLights, lights.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kEnvResponse, env_response.id());
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kShadowDepth, shadow_depth.id());
  glBindBufferBase(GL_ATOMIC_COUNTER_BUFFER, 0, counters.id());
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  glDisable(GL_SCISSOR_TEST);
  glViewport(0, 0, cam.width, cam.height);
  glDepthMask(GL_TRUE);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
}

// 1. Surface pass (two-sided, nearest surface shaded per pixel). Depth first, then shading where
// the depth is the nearest: each pixel is shaded once, as on the CPU (deferred), instead of once
// per overlapping fragment (the BTF lookup is the cost).
void GlRenderer::Impl::surface_pass(const GlScene& s, const Camera& cam) {
  glBindFramebuffer(GL_FRAMEBUFFER, surface_fbo.id());
  glClearNamedFramebufferfv(surface_fbo.id(), GL_COLOR, 0, kClearColor);
  glClearNamedFramebufferfv(surface_fbo.id(), GL_DEPTH, 0, &kClearDepth);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  set_camera(prog.body, cam);
  glProgramUniform1f(prog.body.id(), prog.body.uniform("u_body_gray"), -1.0f);
  prog.body.use();
  surface.draw();
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDepthMask(GL_FALSE);
  glDepthFunc(GL_EQUAL);
  set_camera(prog.surface, cam);
  shading_uniforms(s, prog.surface);
  prog.surface.use();
  surface.draw();
  glDepthMask(GL_TRUE);
  glDepthFunc(GL_LESS);
}

// 2. Depth prepass into every threshold layer: one layered draw, or one draw per layer.
void GlRenderer::Impl::depth_prepass(const GlScene& s, const Camera& cam, bool layered, bool draw_body) {
  const Program& p = layered ? prog.body_layered : prog.body;
  set_camera(p, cam);
  glProgramUniform1f(p.id(), p.uniform("u_body_gray"), s.pattern.base_gray);
  // Per image the body between strands is tinted by the surface layer (pattern_pass's body_tint).
  glProgramUniform1i(p.id(), p.uniform("u_body_tint"), s.composite == CompositeMode::PerImage ? 1 : 0);
  glBindTextureUnit(1, surface_color.id());
  auto clear_and_prepass = [&](GLuint fbo, int instances) {
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glClearNamedFramebufferfv(fbo, GL_COLOR, 0, kClearColor);
    glClearNamedFramebufferfv(fbo, GL_DEPTH, 0, &kClearDepth);
    if (draw_body) {
      p.use();
      body.draw(instances);
    }
  };
  if (layered) {
    clear_and_prepass(layers_fbo.id(), layers);
  } else {
    for (int k = 0; k < layers; ++k) clear_and_prepass(layer_fbo[size_t(k)].id(), 1);
  }
}

// 3. Micropolygons built from the points (and per-image tints from the surface layer).
void GlRenderer::Impl::build_micropolygons(const GlScene& s, const Camera& cam) {
  glClearNamedBufferData(counters.id(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, nullptr);
  const Program& p = prog.build;
  const MicropolygonParams& mp = s.micropolygons;
  set_camera(p, cam);
  shading_uniforms(s, p);
  glProgramUniform1ui(p.id(), p.uniform("u_count"), GLuint(point_count));
  glProgramUniform1f(p.id(), p.uniform("u_height"), mp.height);
  glProgramUniform1f(p.id(), p.uniform("u_width"), mp.width);
  glProgramUniform1f(p.id(), p.uniform("u_switch"), mp.switch_rad);
  glProgramUniform1f(p.id(), p.uniform("u_blend"), mp.blend_rad);
  glProgramUniform1i(p.id(), p.uniform("u_anchor_base"), mp.anchor == Anchor::Base ? 1 : 0);
  glProgramUniform1i(p.id(), p.uniform("u_cull"), mp.cull_backfacing ? 1 : 0);
  glProgramUniform1f(p.id(), p.uniform("u_cull_min_cos"), mp.cull_min_cos);
  glProgramUniform2f(p.id(), p.uniform("u_image_size"), float(std::max(1, mp.image_width)),
                     float(std::max(1, mp.image_height)));
  glProgramUniform1f(p.id(), p.uniform("u_strand_texels"), mp.strand_texels);
  glProgramUniform1f(p.id(), p.uniform("u_max_sharpen"), mp.max_sharpen);
  glProgramUniform1i(p.id(), p.uniform("u_view_count"), GLint(s.unit->views.size()));
  glProgramUniform1i(p.id(), p.uniform("u_anisotropic"), s.unit->kind == UnitKind::Anisotropic ? 1 : 0);
  glProgramUniform1i(p.id(), p.uniform("u_blend_views"), s.select == UnitSelect::Blend ? 1 : 0);
  glProgramUniform1i(p.id(), p.uniform("u_per_image"), s.composite == CompositeMode::PerImage ? 1 : 0);
  glProgramUniform1f(p.id(), p.uniform("u_depth_tolerance"), s.tint_depth_tolerance);
  glBindTextureUnit(1, surface_color.id());
  glBindTextureUnit(2, surface_depth.id());
  p.use();
  glDispatchCompute(GLuint((point_count + 63) / 64), 1, 1);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_ATOMIC_COUNTER_BARRIER_BIT |
                  GL_BUFFER_UPDATE_BARRIER_BIT);
}

// 4. Pattern pass: alpha-tested micropolygons into the K layers, then averaged.
void GlRenderer::Impl::pattern_pass(const GlScene& s, const Camera& cam, bool layered) {
  const int K = layers;
  glBindTextureUnit(0, unit_images.id());
  const Program& pat = layered ? prog.pattern_layered : prog.pattern;
  set_camera(pat, cam);
  glProgramUniform1ui(pat.id(), pat.uniform("u_count"), GLuint(point_count));
  glProgramUniform1f(pat.id(), pat.uniform("u_threshold_jitter"), s.pattern.threshold_jitter);
  glBindVertexArray(empty_vao.id());
  pat.use();
  if (layered) {
    float thr[kMaxLayers] = {};
    for (int k = 0; k < K; ++k) thr[k] = s.pattern.thresholds[size_t(k)];
    glProgramUniform1fv(pat.id(), pat.uniform("u_thresholds"), kMaxLayers, thr);
    glBindFramebuffer(GL_FRAMEBUFFER, layers_fbo.id());
    glDrawArraysInstanced(GL_TRIANGLES, 0, 6, GLsizei(point_count * size_t(K)));
  } else {
    for (int k = 0; k < K; ++k) {
      glProgramUniform1f(pat.id(), pat.uniform("u_threshold"), s.pattern.thresholds[size_t(k)]);
      glBindFramebuffer(GL_FRAMEBUFFER, layer_fbo[size_t(k)].id());
      glDrawArraysInstanced(GL_TRIANGLES, 0, 6, GLsizei(point_count));
    }
  }
  glDisable(GL_DEPTH_TEST);
  glBindFramebuffer(GL_FRAMEBUFFER, pattern_fbo.id());
  glProgramUniform1i(prog.resolve.id(), prog.resolve.uniform("u_layer_count"), K);
  glBindTextureUnit(0, layer_color.id());
  fullscreen(prog.resolve);
}

// 5. Composite: per pixel (after composite_per_pixel's fill: the nearest drawn surface colour
// under the fur's silhouette), per image, or the surface alone.
void GlRenderer::Impl::composite(const GlScene& s, const Camera& cam, bool has_unit) {
  const bool per_image = s.composite == CompositeMode::PerImage;
  GLuint surface_for_composite = surface_color.id();
  local_used = false;
  int mode = 2;
  if (has_unit && !per_image) {
    mode = 0;
    local_mean(cam, s);
    glBindFramebuffer(GL_FRAMEBUFFER, fill_fbo.id());
    glBindTextureUnit(0, surface_color.id());
    glBindTextureUnit(1, pattern.id());
    glProgramUniform1i(prog.fill.id(), prog.fill.uniform("u_radius"),
                       fill_radius_for(cam, s.bounds, s.micropolygons.height));
    fullscreen(prog.fill);
    surface_for_composite = fill.id();
  } else if (has_unit) {
    mode = 1;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, final_fbo.id());
  glBindTextureUnit(0, surface_for_composite);
  glBindTextureUnit(1, pattern_layer().id());
  const Program& c = prog.composite;
  glProgramUniform1i(c.id(), c.uniform("u_mode"), mode);
  glProgramUniform4f(c.id(), c.uniform("u_background"), s.background.x, s.background.y, s.background.z,
                     s.background.w);
  fullscreen(c);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

// The per-pixel composite's pattern over its local mean (composite.cpp's LocalMean): the
// blocks (localmean.frag), then the pattern with each covered pixel's gray multiplied by its
// factor (localnorm.frag) into pattern_norm. Not for a tinted (RGB) pattern, as on the CPU.
void GlRenderer::Impl::local_mean(const Camera& cam, const GlScene& s) {
  const int block =
      s.tints.empty() ? local_mean_block_for(cam, s.bounds, s.micropolygons.height, s.local_mean) : 0;
  local_used = block > 0;
  if (!local_used) return;
  const int bw = (width + block - 1) / block, bh = (height + block - 1) / block;
  if (bw != local_w || bh != local_h) {
    local_blocks = make_2d(GL_R32F, bw, bh);
    local_fbo = color_fbo(local_blocks, nullptr, "local mean");
    local_w = bw, local_h = bh;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, local_fbo.id());
  glViewport(0, 0, bw, bh);
  glBindTextureUnit(1, pattern.id());
  for (const Program* p : {&prog.localmean, &prog.localnorm}) {
    glProgramUniform1i(p->id(), p->uniform("u_block"), block);
    glProgramUniform2i(p->id(), p->uniform("u_blocks"), bw, bh);
  }
  fullscreen(prog.localmean);
  glBindFramebuffer(GL_FRAMEBUFFER, pattern_norm_fbo.id());
  glViewport(0, 0, width, height);
  glBindTextureUnit(2, local_blocks.id());
  fullscreen(prog.localnorm);
}

std::vector<Vec4> point_bounce(const Scene& sc) {
  std::vector<Vec4> b;
  if (sc.bounce().empty() && sc.horizon_lift().empty()) return b;
  b.reserve(sc.point_shading().size());
  for (const ShadePoint& sp : sc.point_shading()) b.push_back(Vec4(sp.bounce, sp.horizon_lift));
  return b;
}

GlScene gl_scene(const Scene& sc) {
  GlScene s;
  s.surface = sc.surface_geometry();
  s.body = sc.body_geometry();
  const SurfacePoints& pts = sc.points();
  s.positions = pts.position;
  s.normals = pts.normal;
  s.tilts = pts.tilt;
  if (pts.has_uv) s.uvs = pts.uv;
  s.scales = pts.scale;
  s.tints = pts.tint;
  s.bounce = point_bounce(sc);
  s.unit = sc.unit();
  s.btf = sc.btf();
  const SceneDesc& d = sc.desc();
  s.select = d.unit.select;
  s.uv_scale = d.btf.uv_scale;
  s.exposure = d.exposure;
  s.lights = sc.lights();
  s.environment = sc.environment();
  s.env_response = sc.env_response();
  s.micropolygons = sc.micropolygons();
  s.pattern = sc.pattern();
  s.depth_prepass = d.micropolygons.depth_prepass;
  s.composite = d.composite;
  s.local_mean = d.pattern.local_mean;
  s.background = d.image.background;
  s.tint_depth_tolerance = sc.tint_depth_tolerance();
  s.bounds = sc.bounds();
  return s;
}

GlRenderer::GlRenderer(GlScene scene) : scene_(std::move(scene)), impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.shading = scene_.btf ? Shading::Btf : scene_.unit ? Shading::White : Shading::Lambert;
  layered_ = has_vertex_layer();
  m.prog = compile_programs(m.shading, layered_);
  m.empty_vao = make_vertex_array();
  m.points = make_buffer(), m.micros = make_buffer(), m.views = make_buffer(), m.by_theta = make_buffer();
  m.roots = make_buffer();
  m.btf = make_buffer(), m.hemi = make_buffer(), m.lights = make_buffer(), m.counters = make_buffer();
  m.shadow_depth = make_buffer();
  buffer_data(m.counters, 16, nullptr);
  m.env_response = make_buffer();
  buffer_data(m.env_response, 16, nullptr);
  m.env_map = make_2d(GL_RGBA32F, Environment::kMapWidth, Environment::kMapHeight);
  geometry_changed();
  points_changed();

  if (scene_.btf) {
    const LowPassBtf& b = *scene_.btf;
    buffer_data(m.btf, b.data());
    m.tables = btf_tables(b);
    buffer_data(m.hemi, m.tables.words);
  } else {
    buffer_data(m.btf, 16, nullptr);
    buffer_data(m.hemi, 16, nullptr);
  }

  if (scene_.unit) {
    const MaterialUnit& u = *scene_.unit;
    PELT_CHECK(u.finalized()) << "GlRenderer needs a finalized material unit";
    const UnitTexture& tex = u.texture;
    const int n = tex.view_count();
    const UnitTexture::Level& l0 = tex.level(0, 0);
    for (int v = 1; v < n; ++v) {
      const UnitTexture::Level& lv = tex.level(v, 0);
      if (lv.width != l0.width || lv.height != l0.height) {
        throw InputError(
            u.name.empty() ? "material unit" : u.name,
            "the GL backend keeps a unit's views in one texture array, so they must all be the same "
            "size: view 0 is " +
                std::to_string(l0.width) + "x" + std::to_string(l0.height) + ", view " + std::to_string(v) +
                " is " + std::to_string(lv.width) + "x" + std::to_string(lv.height));
      }
    }
    m.unit_levels = tex.level_count(0);
    m.unit_images = make_texture(GL_TEXTURE_2D_ARRAY);
    glTextureStorage3D(m.unit_images.id(), m.unit_levels, GL_RG32F, l0.width, l0.height, n);
    // The CPU's pyramids as they are: premultiplied gray + alpha, rows bottom-up like GL's.
    for (int v = 0; v < n; ++v) {
      for (int k = 0; k < m.unit_levels; ++k) {
        const UnitTexture::Level& L = tex.level(v, k);
        glTextureSubImage3D(m.unit_images.id(), k, 0, 0, v, L.width, L.height, 1, GL_RG, GL_FLOAT,
                            tex.texels().data() + L.offset);
      }
    }
    glTextureParameteri(m.unit_images.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTextureParameteri(m.unit_images.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(m.unit_images.id(), GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(m.unit_images.id(), GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTextureParameteri(m.unit_images.id(), GL_TEXTURE_MAX_LEVEL, m.unit_levels - 1);
    std::vector<Vec4> views;
    for (int v = 0; v < n; ++v) views.emplace_back(u.directions[size_t(v)], u.views[size_t(v)].theta);
    buffer_data(m.views, views);
    buffer_data(m.by_theta, u.by_theta);
    // build_micropolygons()'s roots, a view not listed at v = 0.
    std::vector<float> roots = scene_.micropolygons.view_root_v;
    roots.resize(size_t(n), 0.0f);
    buffer_data(m.roots, roots);
  } else {
    buffer_data(m.views, 16, nullptr);
    buffer_data(m.by_theta, 16, nullptr);
    buffer_data(m.roots, 16, nullptr);
  }
  check_gl("uploading the scene");
}

GlRenderer::~GlRenderer() = default;

void GlRenderer::geometry_changed() {
  impl_->surface.upload(scene_.surface, true);
  impl_->body.upload(scene_.body, false);
}

void GlRenderer::points_changed() {
  Impl& m = *impl_;
  const size_t n = scene_.positions.size();
  PELT_CHECK(scene_.normals.size() == n && scene_.tilts.size() == n)
      << "points: inconsistent attribute counts";
  PELT_CHECK(scene_.uvs.empty() || scene_.uvs.size() == n)
      << "points: " << scene_.uvs.size() << " uvs for " << n;
  PELT_CHECK((scene_.scales.empty() || scene_.scales.size() == n) &&
             (scene_.tints.empty() || scene_.tints.size() == n) &&
             (scene_.bounce.empty() || scene_.bounce.size() == n))
      << "points: inconsistent scale, tint or bounce counts";
  check_allocation(n * 80, "GL point buffer");
  std::vector<float> data;
  data.reserve(n * 20);
  for (size_t i = 0; i < n; ++i) {
    const Vec3 p = scene_.positions[i], nn = scene_.normals[i], t = scene_.tilts[i];
    const Vec2 uv = scene_.uvs.empty() ? Vec2(0) : scene_.uvs[i];
    const float s = scene_.scales.empty() ? 1.0f : scene_.scales[i];
    const Vec3 c = scene_.tints.empty() ? Vec3(1) : scene_.tints[i];
    const Vec4 b = scene_.bounce.empty() ? Vec4(0) : scene_.bounce[i];
    data.insert(data.end(), {p.x, p.y, p.z, uv.x, nn.x, nn.y, nn.z, uv.y, t.x, t.y,
                             t.z, s,   c.x, c.y,  c.z,  0.0f, b.x,  b.y,  b.z, b.w});
  }
  buffer_data(m.points, data);
  buffer_data(m.micros, n * 112, nullptr);  // sizeof(Micro) in std430
  m.point_count = n;
  check_gl("uploading the points");
}

GLuint GlRenderer::final_texture() const {
  return impl_->final_color.id();
}

void GlRenderer::draw(const Camera& cam, FrameTimings* timings, bool finish) {
  Impl& m = *impl_;
  const GlScene& s = scene_;
  const bool has_unit = s.unit != nullptr && m.point_count > 0;
  const int K = has_unit ? int(s.pattern.thresholds.size()) : 1;
  PELT_CHECK(K >= 1 && K <= kMaxLayers) << K << " thresholds";
  m.resize(cam.width, cam.height, K);
  FrameTimings t;
  const auto t_start = Clock::now();
  auto sync = [&] {
    if (finish) glFinish();
  };
  const bool layered = layered_ && s.pattern.single_traversal;
  m.bind_frame(s, cam);
  m.surface_pass(s, cam);
  m.depth_prepass(s, cam, layered, has_unit && s.depth_prepass);
  sync();
  t.surface_ms = ms_since(t_start);
  uint32_t counts[4] = {0, 0, 0, 0};
  if (has_unit) {
    const auto t0 = Clock::now();
    m.build_micropolygons(s, cam);
    sync();
    t.build_ms = ms_since(t0);
    const auto t1 = Clock::now();
    m.pattern_pass(s, cam, layered);
    sync();
    t.pattern_ms = ms_since(t1);
  }
  glDisable(GL_DEPTH_TEST);
  const auto t2 = Clock::now();
  m.composite(s, cam, has_unit);
  if (has_unit) glGetNamedBufferSubData(m.counters.id(), 0, sizeof counts, counts);
  sync();
  t.composite_ms = ms_since(t2);
  check_gl("rendering a frame");
  last_kept_ = counts[0];
  t.total_ms = ms_since(t_start);
  if (timings) *timings = t;
  last_tints_at_point_ = counts[1];
}

Frame GlRenderer::render(const Camera& cam) {
  Frame f;
  draw(cam, &f.timings, true);
  const auto t0 = Clock::now();
  Impl& m = *impl_;
  f.surface = read_texture(m.surface_color.id(), cam.width, cam.height, 4);
  if (scene_.unit && m.point_count > 0)
    f.pattern = read_texture(m.pattern_layer().id(), cam.width, cam.height,
                             scene_.composite == CompositeMode::PerImage || !scene_.tints.empty() ? 4 : 2);
  f.final = read_texture(m.final_color.id(), cam.width, cam.height, 4);
  f.micropolygons = last_kept_;
  f.tints_computed_at_point = last_tints_at_point_;
  f.timings.composite_ms += ms_since(t0);  // the read-back is part of producing the images
  f.timings.total_ms += ms_since(t0);
  return f;
}

std::vector<Micropolygon> GlRenderer::read_micropolygons(std::vector<Vec3>* tints) const {
  const Impl& m = *impl_;
  std::vector<float> raw(m.point_count * 28);
  glFinish();
  if (!raw.empty())
    glGetNamedBufferSubData(m.micros.id(), 0, GLsizeiptr(raw.size() * sizeof(float)), raw.data());
  check_gl("reading back micropolygons");
  std::vector<Micropolygon> out;
  if (tints) tints->clear();
  for (size_t i = 0; i < m.point_count; ++i) {
    const float* r = raw.data() + i * 28;
    int32_t img[4];
    std::memcpy(img, r + 16, sizeof img);
    if (img[3] == 0) continue;
    Micropolygon mp;
    for (int k = 0; k < 4; ++k) mp.corner[k] = Vec3(r[4 * k], r[4 * k + 1], r[4 * k + 2]);
    mp.point = scene_.positions[i];
    mp.images.count = uint8_t(img[3]);
    for (int k = 0; k < 3; ++k) {
      mp.images.image[k] = uint16_t(k < img[3] ? img[k] : 0);
      mp.images.weight[k] = k < img[3] ? r[20 + k] : 0.0f;
    }
    mp.lod = r[23];
    mp.id = uint32_t(i);
    mp.second_rule = r[7] < 1.0f;  // corner 1's w holds the first rule's weight
    out.push_back(mp);
    if (tints && scene_.composite == CompositeMode::PerImage) tints->emplace_back(r[24], r[25], r[26]);
  }
  return out;
}

void GlRenderer::present(int width, int height, const Vec3& backdrop) {
  Impl& m = *impl_;
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glViewport(0, 0, width, height);
  glBindTextureUnit(0, m.final_color.id());
  glProgramUniform3f(m.prog.display.id(), m.prog.display.uniform("u_backdrop"), backdrop.x, backdrop.y,
                     backdrop.z);
  m.fullscreen(m.prog.display);
}

}  // namespace pelt::gl
