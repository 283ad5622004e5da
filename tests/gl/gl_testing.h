#pragma once
// Shared by the GL tests: one headless context per test binary, and a skip with the driver's
// message where none can be created (the CPU suite still runs everywhere).

#include <gtest/gtest.h>

#ifdef PELT_HAVE_GL
#include <pelt/gl/context.h>

#include <memory>
#include <string>

namespace pelt::testing {

// The process-wide headless context, or null (with the reason in *why) when there is none.
inline pelt::gl::GlContext* shared_gl_context(std::string* why) {
  static std::unique_ptr<pelt::gl::GlContext> ctx;
  static std::string reason;
  static bool tried = false;
  if (!tried) {
    tried = true;
    try {
      ctx = std::make_unique<pelt::gl::GlContext>();
    } catch (const pelt::gl::GlUnavailable& e) {
      reason = e.what();
    }
  }
  if (ctx) ctx->make_current();
  if (why) *why = reason;
  return ctx.get();
}

}  // namespace pelt::testing

// Skips the test (with the driver message) when no OpenGL 4.x context can be created.
#define PELT_REQUIRE_GL()                                                                 \
  do {                                                                                    \
    std::string pelt_gl_why_;                                                             \
    if (!::pelt::testing::shared_gl_context(&pelt_gl_why_)) GTEST_SKIP() << pelt_gl_why_; \
  } while (0)
#else
#define PELT_REQUIRE_GL() GTEST_SKIP() << "pelt was built without the OpenGL backend"
#endif
