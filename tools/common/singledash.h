// RenderMan's tools take long options with one dash ("brickmake -maxerror
// 0.004 -omitgeometry 1 in.ptc out.bkm"); CLI11 only knows "--maxerror".
// SingleDashArgs rewrites the listed names to their double-dash form before
// parsing. Names in `optionalValue` are switches that may be followed by a
// number ("-omitgeometry" or "-omitgeometry 0"); a bare one gets "1".
#pragma once

#include <cctype>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

namespace shl {

class SingleDashArgs {
 public:
  SingleDashArgs(int argc, char** argv, std::initializer_list<std::string_view> names,
                 std::initializer_list<std::string_view> optionalValue = {}) {
    auto isNumber = [](const char* s) {
      if (!*s) return false;
      for (; *s; ++s)
        if (!std::isdigit(static_cast<unsigned char>(*s)) && *s != '.' && *s != '-') return false;
      return true;
    };
    for (int i = 0; i < argc; ++i) {
      std::string a = argv[i];
      if (i > 0 && a.size() > 2 && a[0] == '-' && a[1] != '-') {
        const std::string_view bare = std::string_view(a).substr(1, a.find('=') == std::string::npos
                                                                         ? std::string::npos
                                                                         : a.find('=') - 1);
        bool optional = false, known = false;
        for (auto n : names) known = known || n == bare;
        for (auto n : optionalValue) optional = optional || n == bare;
        if (known || optional) a = "-" + a;
        if (optional && a.find('=') == std::string::npos) {
          args_.push_back(a);
          if (!(i + 1 < argc && isNumber(argv[i + 1]))) args_.push_back("1");
          continue;
        }
      }
      args_.push_back(a);
    }
    for (auto& s : args_) ptrs_.push_back(s.data());
  }
  SingleDashArgs(const SingleDashArgs&) = delete;
  SingleDashArgs& operator=(const SingleDashArgs&) = delete;
  int argc() const { return int(ptrs_.size()); }
  char** argv() { return ptrs_.data(); }

 private:
  std::vector<std::string> args_;
  std::vector<char*> ptrs_;
};

}  // namespace shl
