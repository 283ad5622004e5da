// glTF loader: data URIs, external buffers, GLB containers, node transforms, strides and strips,
// and the message for each kind of malformed file.
#include <pelt/core/error.h>
#include <pelt/geometry/mesh.h>
#include <pelt/io/json_reader.h>

#include <gtest/gtest.h>

#include <cstring>

#include "input_error.h"
#include "testing.h"

namespace pelt {
namespace {

std::string base64(const std::string& in) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < in.size(); i += 3) {
    uint32_t v = uint32_t(uint8_t(in[i])) << 16;
    if (i + 1 < in.size()) v |= uint32_t(uint8_t(in[i + 1])) << 8;
    if (i + 2 < in.size()) v |= uint32_t(uint8_t(in[i + 2]));
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < in.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < in.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

template <class T>
void put(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));  // the test machines are little-endian, as glTF is
  s.append(b, sizeof(T));
}

// A unit square in z = 0: 4 positions, normals (0, 0, 1), uvs, 6 ushort indices: 140 bytes.
std::string quad_bin() {
  std::string s;
  const float p[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  for (float f : p) put(s, f);
  for (int i = 0; i < 4; ++i) put(s, 0.0f), put(s, 0.0f), put(s, 1.0f);
  const float uv[8] = {0, 0, 1, 0, 1, 1, 0, 1};
  for (float f : uv) put(s, f);
  const uint16_t idx[6] = {0, 1, 2, 0, 2, 3};
  for (uint16_t i : idx) put(s, i);
  return s;
}

Json quad_doc(const Json& buffer) {
  return Json{
      {"asset", {{"version", "2.0"}}},
      {"buffers", Json::array({buffer})},
      {"bufferViews", Json::array({{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 128}},
                                   {{"buffer", 0}, {"byteOffset", 128}, {"byteLength", 12}}})},
      {"accessors",
       Json::array(
           {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
            {{"bufferView", 0}, {"byteOffset", 48}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
            {{"bufferView", 0}, {"byteOffset", 96}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
            {{"bufferView", 1}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}})},
      {"meshes",
       Json::array(
           {{{"primitives", Json::array({{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}}},
                                          {"indices", 3}}})}}})}};
}

Json data_uri_doc() {
  return quad_doc(
      {{"byteLength", 140}, {"uri", "data:application/octet-stream;base64," + base64(quad_bin())}});
}

std::string glb(const std::string& json, const std::string& bin, uint32_t version = 2) {
  std::string j = json, b = bin;
  while (j.size() % 4) j += ' ';
  while (b.size() % 4) b += '\0';
  std::string out = "glTF";
  put(out, version);
  put(out, uint32_t(12 + 8 + j.size() + (b.empty() ? 0 : 8 + b.size())));
  put(out, uint32_t(j.size())), put(out, uint32_t(0x4E4F534A));
  out += j;
  if (!b.empty()) {
    put(out, uint32_t(b.size())), put(out, uint32_t(0x004E4942));
    out += b;
  }
  return out;
}

std::string gltf_error(const Json& doc) {
  return testing::input_error([&] { parse_gltf(doc.dump(), "m.gltf", "."); });
}

std::string gltf_error(const std::string& bytes, const char* name = "m.gltf") {
  return testing::input_error([&] { parse_gltf(bytes, name, "."); });
}

void expect_quad(const Mesh& m) {
  ASSERT_EQ(m.positions.size(), 4u);
  EXPECT_EQ(m.triangles.size(), 2u);
  EXPECT_NEAR(m.surface_area(), 1.0, 1e-9);
  EXPECT_TRUE(m.normals_from_file);
  ASSERT_TRUE(m.has_uvs());
  EXPECT_FLOAT_EQ(m.uvs[0].y, 1.0f);  // v flipped to the bottom-left origin
  EXPECT_FLOAT_EQ(m.uvs[2].y, 0.0f);
  EXPECT_FLOAT_EQ(m.uvs[1].x, 1.0f);
  EXPECT_NEAR(m.face_normal(0).z, 1.0f, 1e-6f);
}

}  // namespace

TEST(Gltf, DataUri) {
  expect_quad(parse_gltf(data_uri_doc().dump(), "m.gltf", "."));
}

TEST(Gltf, ExternalBufferAndNodeTransforms) {
  testing::TempDir tmp;
  testing::write_text(tmp / "quad data.bin", quad_bin());
  Json doc = quad_doc({{"byteLength", 140}, {"uri", "quad%20data.bin"}});
  testing::write_text(tmp / "plain.gltf", doc.dump());
  expect_quad(load_mesh(tmp / "plain.gltf"));  // no nodes: the mesh as it is

  // Scene 1 holds a translated instance, and a scaled parent of a rotated instance.
  const double h = std::sqrt(0.5);
  doc["nodes"] = Json::array({{{"mesh", 0}, {"translation", {10, 0, 0}}},
                              {{"children", {2}}, {"scale", {2, 2, 2}}},
                              {{"mesh", 0}, {"rotation", {0, 0, h, h}}},
                              {{"mesh", 0}}});
  doc["scenes"] = Json::array({{{"nodes", {3}}}, {{"nodes", {0, 1}}}});
  doc["scene"] = 1;
  testing::write_text(tmp / "nodes.gltf", doc.dump());
  const Mesh m = load_mesh(tmp / "nodes.gltf");
  ASSERT_EQ(m.positions.size(), 8u);
  EXPECT_EQ(m.triangles.size(), 4u);
  EXPECT_NEAR(m.surface_area(), 5.0, 1e-6);
  EXPECT_EQ(m.positions[1], Vec3(11, 0, 0));
  EXPECT_NEAR(m.positions[5].x, 0.0f, 1e-6f);  // (1, 0, 0) turned 90° about z, then doubled
  EXPECT_NEAR(m.positions[5].y, 2.0f, 1e-6f);
  for (const Vec3& n : m.normals) EXPECT_NEAR(n.z, 1.0f, 1e-6f);

  // A mirroring matrix reverses the winding, so the front stays where the normals point.
  doc["nodes"] = Json::array({{{"mesh", 0}, {"matrix", {-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}}}});
  doc.erase("scenes");
  doc.erase("scene");
  const Mesh mirrored = parse_gltf(doc.dump(), "m.gltf", tmp.path());
  EXPECT_EQ(mirrored.positions[1], Vec3(-1, 0, 0));
  EXPECT_NEAR(mirrored.face_normal(0).z, 1.0f, 1e-6f);
  EXPECT_NEAR(mirrored.normals[0].z, 1.0f, 1e-6f);
}

TEST(Gltf, Glb) {
  Json doc = quad_doc({{"byteLength", 140}});
  const std::string bytes = glb(doc.dump(), quad_bin());
  expect_quad(parse_gltf(bytes, "m.glb", "."));
  testing::TempDir tmp;
  testing::write_text(tmp / "quad.glb", bytes);
  expect_quad(load_mesh(tmp / "quad.glb"));
  const auto r = testing::run_pelt("info " + (tmp / "quad.glb").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("faces:      2 triangles\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("uvs:        yes\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("normals:    from the file\n"), std::string::npos) << r.out;

  EXPECT_EQ(gltf_error(glb(doc.dump(), quad_bin(), 1), "m.glb"),
            "m.glb: GLB version 1 is not supported (expected 2)");
  EXPECT_EQ(gltf_error(bytes.substr(0, 10), "m.glb"), "m.glb: GLB file ends inside its 12-byte header");
  EXPECT_EQ(gltf_error(bytes.substr(0, bytes.size() - 4), "m.glb"),
            "m.glb: the GLB header gives a length of " + std::to_string(bytes.size()) +
                " bytes but the file has " + std::to_string(bytes.size() - 4));
  std::string long_chunk = bytes;
  long_chunk[12] = char(0xff);  // the JSON chunk's length
  long_chunk[13] = char(0xff);
  EXPECT_NE(gltf_error(long_chunk, "m.glb").find("m.glb: GLB chunk 0 says it holds"), std::string::npos);
  doc["buffers"][0]["byteLength"] = 141;
  EXPECT_EQ(gltf_error(glb(doc.dump(), quad_bin()), "m.glb"),
            "m.glb: buffers[0]: byteLength is 141 but the GLB's BIN chunk holds only 140 bytes");
  EXPECT_EQ(gltf_error(quad_doc({{"byteLength", 140}})), "m.gltf: buffers[0]: has no uri");
}

TEST(Gltf, InterleavedByteIndicesStripAndSkippedModes) {
  std::string bin;
  const float p[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (const auto& v : p)
    put(bin, v[0]), put(bin, v[1]), put(bin, 0.0f), put(bin, uint16_t(65535)), put(bin, uint16_t(0));
  for (uint8_t i : {0, 1, 3, 2}) put(bin, i);  // a strip of two triangles
  const Json doc = {
      {"asset", {{"version", "2.0"}}},
      {"buffers", {{{"byteLength", bin.size()}, {"uri", "data:;base64," + base64(bin)}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteLength", 64}, {"byteStride", 16}},
        {{"buffer", 0}, {"byteOffset", 64}, {"byteLength", 4}}}},
      {"accessors",
       {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
        {{"bufferView", 0},
         {"byteOffset", 12},
         {"componentType", 5123},
         {"normalized", true},
         {"count", 4},
         {"type", "VEC2"}},
        {{"bufferView", 1}, {"componentType", 5121}, {"count", 4}, {"type", "SCALAR"}}}},
      {"meshes",
       {{{"primitives",
          {{{"attributes", {{"POSITION", 0}, {"TEXCOORD_0", 1}}}, {"indices", 2}, {"mode", 5}},
           {{"attributes", {{"POSITION", 0}}}, {"mode", 0}},        // points: skipped
           {{"attributes", {{"POSITION", 0}}}, {"mode", 6}}}}}}}};  // a fan of the vertices in order
  const Mesh m = parse_gltf(doc.dump(), "m.gltf", ".");
  ASSERT_EQ(m.positions.size(), 8u);
  EXPECT_EQ(m.triangles.size(), 4u);
  EXPECT_NEAR(m.surface_area(), 2.0, 1e-9);
  for (size_t t = 0; t < m.triangles.size(); ++t) EXPECT_NEAR(m.face_normal(t).z, 1.0f, 1e-6f);
  EXPECT_FALSE(m.normals_from_file);
  ASSERT_TRUE(m.has_uvs());
  EXPECT_FLOAT_EQ(m.uvs[0].x, 1.0f);  // normalized 65535
  EXPECT_FLOAT_EQ(m.uvs[0].y, 1.0f);
  EXPECT_FLOAT_EQ(m.uvs[5].x, 0.0f);  // the fan has no TEXCOORD_0

  Json points = doc;
  points["meshes"][0]["primitives"].erase(2);
  points["meshes"][0]["primitives"].erase(0);
  EXPECT_EQ(gltf_error(points),
            "m.gltf: the file has no triangle primitives (1 other primitives skipped: points, lines or no "
            "POSITION)");
  Json narrow = doc;
  narrow["bufferViews"][0]["byteStride"] = 8;
  EXPECT_EQ(gltf_error(narrow),
            "m.gltf: bufferViews[0].byteStride: 8 is smaller than the 12-byte elements of accessors[0]");
}

TEST(Gltf, Errors) {
  EXPECT_EQ(
      gltf_error(std::string("{\"asset\": ")),
      "m.gltf: invalid JSON: parse error at line 1, column 11: syntax error while parsing value - unexpected "
      "end of input; expected '[', '{', or a literal");
  EXPECT_EQ(gltf_error(std::string("{\"asset\": 1e999}")),
            "m.gltf: invalid JSON: number overflow parsing '1e999'");
  EXPECT_EQ(gltf_error(Json{{"meshes", Json::array()}}), "m.gltf: no asset object (is this a glTF file?)");
  EXPECT_EQ(gltf_error(Json{{"asset", {{"version", "1.0"}}}}),
            "m.gltf: asset.version: glTF \"1.0\" is not supported (expected 2.x)");
  EXPECT_EQ(gltf_error(Json{{"asset", {{"version", "2.0"}}}, {"meshes", Json::object()}}),
            "m.gltf: meshes: expected an array, got an object");

  auto with = [](Json d, const std::string& ptr, const Json& v) {
    d[Json::json_pointer(ptr)] = v;
    return d;
  };
  const Json doc = data_uri_doc();
  EXPECT_EQ(
      gltf_error(with(doc, "/extensionsRequired", {"KHR_draco_mesh_compression"})),
      "m.gltf: the file requires the glTF extension KHR_draco_mesh_compression, which pelt does not read");
  EXPECT_EQ(gltf_error(with(doc, "/accessors/0/count", 11)),
            "m.gltf: accessors[0]: 11 elements of 12 bytes every 12 from byteOffset 0 need 132 bytes but "
            "bufferViews[0] has 128");
  EXPECT_EQ(gltf_error(with(doc, "/accessors/1/byteOffset", 1e19)),
            "m.gltf: accessors[1]: 4 elements of 12 bytes every 12 from byteOffset 10000000000000000000 need "
            "10000000000000000048 bytes but bufferViews[0] has 128");
  EXPECT_EQ(gltf_error(with(doc, "/accessors/0/count", -1)),
            "m.gltf: accessors[0].count: expected a non-negative integer, got -1");
  EXPECT_EQ(gltf_error(with(doc, "/accessors/0/count", "4")),
            "m.gltf: accessors[0].count: expected a non-negative integer, got \"4\"");
  EXPECT_EQ(gltf_error(with(doc, "/bufferViews/0/byteLength", 200)),
            "m.gltf: bufferViews[0]: bytes 0 to 200 lie outside buffers[0] (140 bytes)");
  EXPECT_EQ(gltf_error(with(doc, "/buffers/0/byteLength", 200)),
            "m.gltf: buffers[0]: byteLength is 200 but its data URI holds only 140 bytes");
  EXPECT_EQ(gltf_error(with(doc, "/buffers/0/uri", "data:;base64,AA*A")),
            "m.gltf: buffers[0].uri: invalid base64 character at offset 2 of the data");
  EXPECT_EQ(gltf_error(with(doc, "/buffers/0/uri", "data:text/plain,hello")),
            "m.gltf: buffers[0].uri: only base64 data URIs are supported");
  EXPECT_EQ(gltf_error(with(doc, "/buffers/0/uri", "https://example.com/x.bin")),
            "m.gltf: buffers[0].uri: only relative file paths and data: URIs are supported, got "
            "\"https://example.com/x.bin\"");
  EXPECT_EQ(gltf_error(with(doc, "/buffers", Json::array())),
            "m.gltf: bufferViews[0].buffer: 0 is out of range (buffers has 0 entries)");
  {
    testing::TempDir tmp;
    try {
      parse_gltf(with(doc, "/buffers/0/uri", "missing.bin").dump(), "m.gltf", tmp.path());
      ADD_FAILURE();
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()),
                "m.gltf: buffers[0].uri: " + (tmp / "missing.bin").string() + ": no such file");
    }
  }
  EXPECT_EQ(
      gltf_error(with(doc, "/meshes/0/primitives/0/attributes/POSITION", 7)),
      "m.gltf: meshes[0].primitives[0].attributes.POSITION: 7 is out of range (accessors has 4 entries)");
  EXPECT_EQ(gltf_error(with(doc, "/accessors/0/type", "VEC2")),
            "m.gltf: accessors[0].type: expected \"VEC3\" for the POSITION of meshes[0].primitives[0], got "
            "\"VEC2\"");
  EXPECT_EQ(
      gltf_error(with(doc, "/accessors/3/componentType", 5126)),
      "m.gltf: accessors[3].componentType: expected 5121, 5123 or 5125 (unsigned byte, short or int) for the "
      "indices of meshes[0].primitives[0], got 5126");
  EXPECT_EQ(gltf_error(with(doc, "/accessors/0/componentType", 5124)),
            "m.gltf: accessors[0].componentType: expected 5120, 5121, 5122, 5123, 5125 or 5126, got 5124");
  EXPECT_EQ(gltf_error(with(doc, "/accessors/3/count", 5)),
            "m.gltf: meshes[0].primitives[0]: 5 corners (TRIANGLES) is not a multiple of 3");
  EXPECT_EQ(gltf_error(with(doc, "/accessors/1/count", 3)),
            "m.gltf: meshes[0].primitives[0].attributes.NORMAL: has 3 entries but POSITION has 4");
  EXPECT_EQ(gltf_error(with(doc, "/accessors/0/sparse", {{"count", 1}})),
            "m.gltf: accessors[0]: sparse accessors are not supported");
  EXPECT_EQ(gltf_error(with(doc, "/accessors/0/bufferView", nullptr)),
            "m.gltf: accessors[0]: has no bufferView (accessors of zeros are not supported)");
  EXPECT_EQ(gltf_error(with(doc, "/meshes/0/primitives/0/mode", 9)),
            "m.gltf: meshes[0].primitives[0].mode: expected 0 to 6, got 9");

  std::string bin = quad_bin();
  const uint16_t nine = 9;
  std::memcpy(&bin[138], &nine, 2);
  EXPECT_EQ(gltf_error(with(doc, "/buffers/0/uri", "data:;base64," + base64(bin))),
            "m.gltf: meshes[0].primitives[0].indices: entry 5 is 9, out of range for the 4 vertices of its "
            "POSITION");
  bin = quad_bin();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&bin[12], &nan, 4);
  EXPECT_EQ(gltf_error(with(doc, "/buffers/0/uri", "data:;base64," + base64(bin))),
            "m.gltf: vertex 2 has a NaN or infinite coordinate");

  // The node hierarchy.
  EXPECT_EQ(gltf_error(with(with(doc, "/nodes", {{{"children", {1}}}, {{"children", {0}}, {"mesh", 0}}}),
                            "/scenes", {{{"nodes", {0}}}})),
            "m.gltf: nodes[0]: is reached twice in the node hierarchy (a cycle, or a node with two parents)");
  EXPECT_EQ(gltf_error(with(
                doc, "/nodes",
                {{{"children", {1}}, {"mesh", 0}}, {{"children", {2}}}, {{"mesh", 0}}, {{"children", {2}}}})),
            "m.gltf: nodes[2]: is reached twice in the node hierarchy (a cycle, or a node with two parents)");
  EXPECT_EQ(gltf_error(with(doc, "/nodes", {{{"mesh", 3}}})),
            "m.gltf: nodes[0].mesh: 3 is out of range (meshes has 1 entry)");
  EXPECT_EQ(gltf_error(with(doc, "/nodes", {{{"mesh", 0}, {"children", {5}}}})),
            "m.gltf: nodes[0].children[0]: 5 is out of range (nodes has 1 entry)");
  EXPECT_EQ(gltf_error(with(doc, "/nodes", {{{"mesh", 0}, {"rotation", {0, 0, 0, 0}}}})),
            "m.gltf: nodes[0].rotation: is not a usable quaternion");
  EXPECT_EQ(gltf_error(with(doc, "/nodes", {{{"mesh", 0}, {"scale", {1, 1}}}})),
            "m.gltf: nodes[0].scale: expected an array of 3 numbers, got an array");
  EXPECT_EQ(
      gltf_error(with(with(doc, "/nodes", {{{"mesh", 0}}, Json::object()}), "/scenes", {{{"nodes", {1}}}})),
      "m.gltf: scenes[0] holds no mesh");
  EXPECT_EQ(gltf_error(with(with(doc, "/nodes", {{{"mesh", 0}}}), "/scene", 2)),
            "m.gltf: scene: 2 is out of range (scenes has 0 entries)");
}

}  // namespace pelt
