// Scene scripts (python/script.h): a script and its JSON twin mesh identically, the Python
// module's field values equal the C++ program's, --frame reaches the script, and every kind of
// script error is reported at the script's file and line.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <atomic>
#include <chrono>
#include <future>
#include <random>
#include <thread>
#include <sstream>

#include "blot/blobtree/program.h"
#include "blot/blobtree/scene.h"
#include "blot/polygonize/mesher.h"
#include "blot/python/script.h"
#include "error_helpers.h"

using namespace blot;

namespace {

std::string source(const std::string& rel) { return std::string(BLOT_SOURCE_DIR) + "/" + rel; }

// A script file in a fresh temporary folder.
std::string writeScript(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / ("blot_test_python_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

std::string errorOf(const std::string& path) {
  std::optional<Error> e = test::errorOf([&] { python::runSceneScript(path); });
  return e ? std::string(e->what()) : std::string();
}

}  // namespace

TEST(PythonScripts, ScriptsAndTheirJsonTwinsMeshIdentically) {
  for (const char* name : {"jug", "twist"}) {
    SCOPED_TRACE(name);
    const blobtree::Scene fromPy = python::runSceneScript(source(std::string("scenes/python/") + name + ".py"));
    const blobtree::Scene fromJson = blobtree::loadScene(source(std::string("scenes/") + name + ".json"));
    EXPECT_EQ(fromPy.camera, fromJson.camera);
    EXPECT_EQ(fromPy.style, fromJson.style);
    EXPECT_EQ(fromPy.tree.size(), fromJson.tree.size());
    polygonize::MeshOptions o;
    o.resolution = 96;
    const polygonize::Mesh a = polygonize::polygonize(fromPy.tree, o), b = polygonize::polygonize(fromJson.tree, o);
    EXPECT_GT(a.triangleCount(), 1000u);
    EXPECT_TRUE(a == b) << "the same vertices, normals, colours and triangles";
  }
}

TEST(PythonScripts, PythonValuesEqualTheCppProgram) {
  // The script evaluates the gremlin with the module at 4096 points and writes them; the C++
  // program evaluates the same (float) points: the numbers must be identical.
  const std::string out = writeScript("values.txt", "");
  const std::string path = writeScript("values.py", R"(import blot, numpy as np
scene = blot.load(r")" + source("scenes/gremlin.json") + R"(")
pts = np.random.default_rng(7).uniform(-1.5, 1.5, size=(4096, 3)).astype(np.float32).astype(np.float64)
vals, grads = scene.evaluate(pts)
np.savetxt(r")" + out + R"(", np.hstack([pts, vals[:, None], grads]), fmt="%.9g")
)");
  const blobtree::Scene s = python::runSceneScript(path);
  const blobtree::Program prog = blobtree::Program::compile(s.tree);
  std::ifstream in(out);
  std::vector<float> x, y, z, v, g;
  double c[7];
  while (in >> c[0] >> c[1] >> c[2] >> c[3] >> c[4] >> c[5] >> c[6]) {
    x.push_back(float(c[0])), y.push_back(float(c[1])), z.push_back(float(c[2])), v.push_back(float(c[3]));
    g.insert(g.end(), {float(c[4]), float(c[5]), float(c[6])});
  }
  ASSERT_EQ(x.size(), 4096u);
  std::vector<float> fv(x.size()), gx(x.size()), gy(x.size()), gz(x.size());
  prog.evaluateParallel({x.data(), y.data(), z.data(), x.size()}, {fv.data(), gx.data(), gy.data(), gz.data()});
  int inside = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    ASSERT_EQ(fv[i], v[i]) << i;
    ASSERT_EQ(gx[i], g[3 * i]) << i;
    ASSERT_EQ(gz[i], g[3 * i + 2]) << i;
    inside += fv[i] > 0.5f;
  }
  EXPECT_GT(inside, 50) << "the points sample the model";
}

TEST(PythonScripts, FrameReachesTheScript) {
  for (int frame : {0, 3}) {
    python::ScriptOptions o;
    o.frame = frame;
    const blobtree::Scene s = python::runSceneScript(source("scenes/python/twist.py"), o);
    double rate = -1;
    for (blobtree::NodeId id : s.tree.subtree(s.tree.root()))
      if (s.tree.node(id).type == blobtree::NodeType::Twist) rate = s.tree.node(id).rate;
    EXPECT_NEAR(rate, 0.7 + 0.1 * frame, 1e-12);
  }
}

TEST(PythonScripts, ErrorsNameTheScriptAndLine) {
  const std::string bad = writeScript("bad_node.py", "import blot\n\ndef part(r):\n    return blot.point(radius=r)\n\nscene = part(-2)\n");
  EXPECT_EQ(errorOf(bad).rfind(bad + ":4: Error: ", 0), 0u) << errorOf(bad);
  EXPECT_NE(errorOf(bad).find("radius = -2 is out of range"), std::string::npos);
  const std::string syntax = writeScript("syntax.py", "import blot\nscene = blot.point(\n");
  EXPECT_EQ(errorOf(syntax).rfind(syntax + ":2:", 0), 0u) << errorOf(syntax);
  EXPECT_NE(errorOf(syntax).find("SyntaxError"), std::string::npos);
  const std::string raise = writeScript("raise.py", "import blot\nx = 1\nraise RuntimeError('no model today')\n");
  EXPECT_EQ(errorOf(raise), raise + ":3: RuntimeError: no model today");
  const std::string none = writeScript("none.py", "import blot\nx = blot.point()\n");
  EXPECT_NE(errorOf(none).find("defines no `scene`"), std::string::npos);
  EXPECT_EQ(errorOf(none).rfind(none + ": ", 0), 0u);
  const std::string wrong = writeScript("wrong.py", "scene = 42\n");
  EXPECT_NE(errorOf(wrong).find("`scene` must be a blot.Scene or a blot node, not int"), std::string::npos);
  const std::string imp = writeScript("imp.py", "import blot\nimport no_such_module_here\n");
  EXPECT_EQ(errorOf(imp).rfind(imp + ":2: ModuleNotFoundError: ", 0), 0u) << errorOf(imp);
  EXPECT_NE(errorOf(source("scenes/python/missing.py")).find("cannot open"), std::string::npos);
  // A node alone is a scene with the default camera; the interpreter survives the errors above.
  const std::string node = writeScript("node.py", "import blot\nscene = blot.point(radius=2)\n");
  EXPECT_EQ(python::runSceneScript(node).tree.size(), 1u);
  EXPECT_TRUE(python::isScript("a/b.py"));
  EXPECT_FALSE(python::isScript("a/b.json"));
}

TEST(PythonScripts, ATimeLimitOrCancelStopsTheScript) {
  // A script that never ends is stopped at its time limit, at the line it had reached.
  const std::string loop = writeScript("forever.py", "import blot\nn = 0\nwhile True:\n    n += 1\n");
  python::ScriptOptions o;
  o.timeoutSeconds = 0.3;
  std::optional<Error> e = test::errorOf([&] { python::runSceneScript(loop, o); });
  ASSERT_TRUE(e);
  EXPECT_NE(std::string(e->what()).find("forever.py:"), std::string::npos) << e->what();
  EXPECT_NE(e->message().find("the script was stopped: it ran past its time limit of 0.3 s"), std::string::npos)
      << e->what();
  // Cancelled from another thread (the modeler's Cancel).
  std::atomic<bool> cancel{false};
  python::ScriptOptions c;
  c.cancel = &cancel;
  // The flag may be set before or while the script runs: either way it stops.
  std::thread canceller([&] { cancel.store(true); });
  e = test::errorOf([&] { python::runSceneScript(loop, c); });
  canceller.join();
  ASSERT_TRUE(e);
  EXPECT_NE(e->message().find("the script was stopped: cancelled"), std::string::npos) << e->what();
  // A script that catches exceptions as it goes (`except Exception`, even a bare `except`
  // once) is stopped all the same.
  const std::string stubborn = writeScript("stubborn.py",
                                           "import blot\ntry:\n    while True:\n        pass\nexcept:\n    pass\n"
                                           "while True:\n    try:\n        pass\n    except Exception:\n        pass\n");
  o.timeoutSeconds = 0.3;
  e = test::errorOf([&] { python::runSceneScript(stubborn, o); });
  ASSERT_TRUE(e);
  EXPECT_NE(e->message().find("the script was stopped: it ran past its time limit of 0.3 s"), std::string::npos)
      << e->what();
  // A script that ends in time runs as without a limit, and no stop reaches later code.
  const std::string quick = writeScript("quick.py", "import blot\nscene = blot.point(radius=2)\n");
  o.timeoutSeconds = 30;
  EXPECT_EQ(python::runSceneScript(quick, o).tree.size(), 1u);
  EXPECT_EQ(python::runSceneScript(quick).tree.size(), 1u);
}

TEST(PythonScripts, ScriptsRunOnAnyThreadOneAtATime) {
  // The interpreter is started on this thread; a script then runs on another thread (the
  // modeler's worker), which deadlocks if the starting thread kept the GIL.
  const std::string quick = writeScript("quick_any.py", "import blot\nscene = blot.point(radius=2)\n");
  EXPECT_EQ(python::runSceneScript(quick).tree.size(), 1u);
  const auto onThread = [&](const std::string& path, const python::ScriptOptions& o) {
    auto result = std::make_shared<std::promise<std::size_t>>();
    std::future<std::size_t> f = result->get_future();
    std::thread([=] {
      try {
        result->set_value(python::runSceneScript(path, o).tree.size());
      } catch (...) {
        result->set_exception(std::current_exception());
      }
    }).detach();
    return f;
  };
  const auto within = [](std::future<std::size_t>& f) {
    if (f.wait_for(std::chrono::seconds(60)) != std::future_status::ready) {
      ADD_FAILURE() << "a script on another thread did not finish (the GIL was not released)";
      std::_Exit(1);  // a deadlocked thread cannot be joined
    }
    return f.get();
  };
  std::future<std::size_t> other = onThread(quick, {});
  EXPECT_EQ(within(other), 1u);
  // Two at once: the second waits for the first (they share sys.stdout, sys.argv and
  // blot.frame); both finish with their own scenes, and this thread can still run one.
  const std::string two = writeScript("two_any.py",
                                      "import blot\nn = 0\nfor i in range(200000):\n    n += i\n"
                                      "scene = blot.blend(blot.point(radius=1), blot.point(center=[3, 0, 0], radius=1))\n");
  python::ScriptOptions limited;
  limited.timeoutSeconds = 30;
  std::future<std::size_t> a = onThread(two, limited), b = onThread(quick, {});
  EXPECT_EQ(within(a), 3u);
  EXPECT_EQ(within(b), 1u);
  EXPECT_EQ(python::runSceneScript(quick).tree.size(), 1u);
}
