// Tests of parameter_table.hpp: every field of every parameter struct is in
// the table once. The number of fields of a struct is counted independently
// of the table, by the largest brace initializer the struct accepts, so a
// field added to a struct and not to the table fails here.
#include "finst/parameter_table.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace {

template <typename T>
struct is_leaf_type
    : std::bool_constant<std::is_arithmetic_v<T> || std::is_enum_v<T> || std::is_same_v<T, std::optional<Eigen::Vector3f>>> {};

// Converts to any type a scalar parameter may have, and to no aggregate: a
// nested struct or std::array is then always initialized element by element
// (brace elision), so the count is that of the scalars inside, at every
// depth. (An unrestricted conversion would make some initializations
// ambiguous, and whether a compiler elides where it could also convert
// differs from member to member.)
struct AnyField {
  template <typename T, std::enable_if_t<is_leaf_type<T>::value, int> = 0>
  operator T() const;  // declared only: used in unevaluated contexts
};

// Counting by trying is the point here: Clang's warnings on the elided braces
// and the fields left out of each try are off for this one test.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wmissing-braces"
template <typename T, typename... A>
constexpr auto brace_initializable(int) -> decltype(T{std::declval<A>()...}, true) {
  return true;
}
#pragma GCC diagnostic pop
template <typename T, typename... A>
constexpr bool brace_initializable(...) {
  return false;
}
template <std::size_t>
using any_field_t = AnyField;
template <typename T, std::size_t... I>
constexpr bool initializable_with(std::index_sequence<I...>) {
  return brace_initializable<T, any_field_t<I>...>(0);
}
/// The number of initializers the aggregate T takes at most: its scalars,
/// nested structs' and arrays' elements counted one by one.
template <typename T, std::size_t N = 0>
constexpr std::size_t field_count() {
  if constexpr (N < 256 && initializable_with<T>(std::make_index_sequence<N + 1>{}))
    return field_count<T, N + 1>();
  else
    return N;
}

// The counter itself, on structs of known shape.
struct Three {
  int a = 0;
  double b = 1;
  std::optional<Eigen::Vector3f> c;
  void validate() const {}
};
struct Nested {
  Three three;
  bool flag = false;
  std::array<float, 3> v{0, 0, 0};
  finst::Method m = finst::Method::proposed;
};
static_assert(field_count<Three>() == 3);
static_assert(field_count<Nested>() == 3 + 1 + 3 + 1);  // Three's scalars, the flag, the array's elements, the enum

// Walks the table from `s`: per struct, the scalars the table reaches must be
// as many as the struct holds, each field a distinct member inside it, under
// a distinct name. Returns the scalars reached.
template <typename S>
std::size_t check_section(const S& s, const std::string& path, std::vector<std::string>& problems, std::size_t& leaves) {
  std::size_t visited = 0, initializers = 0;
  std::set<std::string> names;
  std::set<const void*> addresses;
  finst::for_each_field(s, [&](const char* name, const auto& field) {
    using F = std::remove_const_t<std::remove_reference_t<decltype(field)>>;
    ++visited;
    const std::string where = path.empty() ? std::string(name) : path + "." + name;
    if (!names.insert(name).second) problems.push_back(where + ": named twice");
    if (!addresses.insert(&field).second) problems.push_back(where + ": a field visited twice");
    const auto* p = reinterpret_cast<const char*>(&field);
    const auto* begin = reinterpret_cast<const char*>(&s);
    if (p < begin || p + sizeof(F) > begin + sizeof(S)) problems.push_back(where + ": not a member of its struct");
    if constexpr (finst::is_parameter_section_v<F>) {
      initializers += check_section(field, where, problems, leaves);
    } else {
      ++leaves;
      initializers += std::is_same_v<F, std::array<float, 3>> ? 3 : 1;
    }
  });
  if (initializers != field_count<S>())
    problems.push_back((path.empty() ? std::string("IndividuatorConfig") : path) + ": the struct holds " +
                       std::to_string(field_count<S>()) + " scalars, the table's " + std::to_string(visited) + " fields reach " +
                       std::to_string(initializers));
  return initializers;
}

TEST(ParameterTable, NamesEveryFieldOfEveryParameterStructOnce) {
  const finst::IndividuatorConfig c;
  std::vector<std::string> problems;
  std::size_t leaves = 0;
  check_section(c, "", problems, leaves);
  for (const auto& p : problems) ADD_FAILURE() << p;
  // for_each_parameter visits the same leaves, by distinct dotted paths.
  std::set<std::string> paths;
  finst::for_each_parameter(c, [&](const std::string& path, const auto&) { EXPECT_TRUE(paths.insert(path).second) << path; });
  EXPECT_EQ(paths.size(), leaves);
  EXPECT_TRUE(paths.count("front_end.plane.threshold"));
  EXPECT_TRUE(paths.count("sensor.viewpoint"));
  EXPECT_TRUE(paths.count("rectification.gsf.merge_distance"));
}

TEST(ParameterTable, WritesThroughToTheConfig) {
  finst::IndividuatorConfig c;
  finst::for_each_parameter(c, [](const std::string& path, auto& value) {
    using T = std::remove_reference_t<decltype(value)>;
    if constexpr (std::is_same_v<T, double>)
      if (path == "rectification.registration.min_support") value = 7.5;
    if constexpr (std::is_same_v<T, int>)
      if (path == "tracker.window") value = 9;
  });
  EXPECT_EQ(c.rectification.registration.min_support, 7.5);
  EXPECT_EQ(c.tracker.window, 9);
}

}  // namespace
