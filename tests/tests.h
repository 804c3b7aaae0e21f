#ifndef hyfrac_tests_tests_h
#define hyfrac_tests_tests_h

// What every hyfrac unit test needs: a scene from a string, and checks that
// write one stable line each into the file "output" (which numdiff compares
// with the test's .output file), while the measured numbers go to stdout
// (shown by ctest when a test fails).

#include <cmath>
#include <fstream>
#include <hyfrac/simulator/simulator.h>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>

namespace hyfrac_test
{
  inline std::ofstream &
  log()
  {
    static std::ofstream out("output");
    return out;
  }

  /// Writes @p text to a file and returns its name.
  inline std::string
  write_prm(const std::string &name, const std::string &text)
  {
    const std::string file = name + ".prm";
    std::ofstream(file) << text;
    return file;
  }

  /// The "Output" subsection of a test scene: no frames, no progress lines,
  /// statistics every @p frame_interval (0: first and last row only).
  inline std::string
  output_section(const std::string &directory, const double frame_interval = 0)
  {
    std::ostringstream interval;
    interval << std::setprecision(17) << frame_interval;
    return "\nsubsection Output\n  set Directory = " + directory
           + "\n  set Write frames = false\n  set Frame interval = "
           + interval.str() + "\n  set Progress interval = 0\nend\n";
  }

  /// The "Material" subsection of a hypoelastic body.
  inline std::string
  material_section(const double density,
                   const double youngs_modulus,
                   const double poisson_ratio)
  {
    return "\n    subsection Material\n      set Density = "
           + std::to_string(density) + "\n      set Young's modulus = "
           + std::to_string(youngs_modulus) + "\n      set Poisson's ratio = "
           + std::to_string(poisson_ratio) + "\n    end\n";
  }

  /// The patch-test scene: an irregular mesh (a sphere of radius 1, 168
  /// tetrahedra) moving with v = A X (1/s, X the reference position): the
  /// boundary nodes prescribed, the interior nodes starting on the field and
  /// free, no gravity, until @p end_time. @p material is the body's
  /// "Material" subsection.
  inline std::string
  patch_scene(const std::string &name,
              const double (&A)[3][3],
              const double       end_time,
              const std::string &material)
  {
    std::string velocity;
    for (unsigned int i = 0; i < 3; ++i)
      velocity += (i ? "; " : "") + std::to_string(A[i][0]) + "*x + "
                  + std::to_string(A[i][1]) + "*y + " + std::to_string(A[i][2])
                  + "*z";
    return "subsection Simulation\n  set End time = " + std::to_string(end_time)
           + "\n  set Gravity = 0, 0, 0\nend\n" + output_section(name)
           + "subsection Bodies\n  set Names = ball\n  subsection ball\n"
             "    set Mesh = sphere\n    set Radius = 1\n"
             "    set Refinements = 0\n    set Initial velocity function = "
           + velocity
           + "\n    subsection Boundary conditions\n"
             "      set Prescribed velocity boundaries = 0\n"
             "      set Prescribed velocity = "
           + velocity + "\n    end\n" + material + "  end\nend\n";
  }

  /// Checks |value - reference| <= tolerance * |reference| (or absolute, if
  /// the reference is zero) and logs the outcome.
  inline bool
  check(const std::string &what,
        const double       value,
        const double       reference,
        const double       tolerance)
  {
    const double scale = reference == 0 ? 1.0 : std::abs(reference);
    const double error = std::abs(value - reference) / scale;
    const bool   ok    = error <= tolerance;
    std::cout << std::setprecision(10) << what << ": " << value
              << " (reference " << reference << ", error " << error
              << ", tolerance " << tolerance << ")" << std::endl;
    log() << what << ": " << (ok ? "OK" : "FAILED") << std::endl;
    return ok;
  }

  /// Logs whether @p condition holds.
  inline bool
  check_true(const std::string &what, const bool condition)
  {
    std::cout << what << ": " << condition << std::endl;
    log() << what << ": " << (condition ? "OK" : "FAILED") << std::endl;
    return condition;
  }
} // namespace hyfrac_test

#endif
