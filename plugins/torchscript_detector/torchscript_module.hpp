#pragma once
// What the `torchscript` detector and feature matcher share: opening a user's TorchScript
// export, running it, and describing what it returned, so that every error names the config
// key, the file and what was found against what the contract (docs/torchscript.md) expects.
// Include it only from a plugin's one torch translation unit (it pulls in <torch/script.h>).
#include <ATen/Parallel.h>
#include <torch/script.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "qnav/error.hpp"

namespace qnav::torchscript {

// A LibTorch message without its C++ backtrace, on one line.
inline std::string torch_message(const c10::Error& e) {
  std::string text = e.what_without_backtrace();
  for (char& c : text)
    if (c == '\n') c = ' ';
  return text;
}

// "[5, 3]"
inline std::string shape_of(const at::Tensor& t) {
  std::string s = "[";
  for (int64_t i = 0; i < t.dim(); ++i) s += (i ? ", " : "") + std::to_string(t.size(i));
  return s + "]";
}

// "float tensor [5, 3]", "tuple of 2", "dict", "int", ... for error messages.
inline std::string describe(const c10::IValue& v) {
  if (v.isTensor()) {
    const at::Tensor& t = v.toTensor();
    return std::string(c10::toString(t.scalar_type())) + " tensor " + shape_of(t);
  }
  if (v.isTuple()) return "tuple of " + std::to_string(v.toTupleRef().elements().size());
  if (v.isList()) return "list of " + std::to_string(v.toListRef().size());
  if (v.isGenericDict()) return "dict";
  return v.tagKind();
}

// A TorchScript module on the CPU in eval mode, opened from `path`, the value of config key
// `key` (for example "pipeline.detector.model"). Throws ConfigError naming the key and the
// path when the path is empty, names no file, or holds something torch::jit::load refuses.
inline torch::jit::Module load_module(const std::string& key, const std::string& path) {
  if (path.empty())
    throw ConfigError(key + ": no file given; set it to a TorchScript export (see docs/torchscript.md)");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw ConfigError(key + ": '" + path + "': no such file");
  try {
    torch::jit::Module module = torch::jit::load(path, torch::kCPU);
    module.eval();
    return module;
  } catch (const c10::Error& e) {
    throw ConfigError(key + ": '" + path + "' is not a TorchScript file LibTorch can load (torch::jit::load: " +
                      torch_message(e) + "); save a torch.jit.script or torch.jit.trace of the model with .save()");
  }
}

// How many inputs `forward` takes, not counting `self`.
inline size_t forward_arity(const torch::jit::Module& module) {
  const auto& arguments = module.get_method("forward").function().getSchema().arguments();
  return arguments.empty() ? 0 : arguments.size() - 1;
}

// module.forward(inputs); a TorchScript runtime error becomes qnav::Error naming `what` (the
// module's file and the inputs it was given).
inline c10::IValue run(torch::jit::Module& module, std::vector<c10::IValue> inputs, const std::string& what) {
  try {
    c10::InferenceMode inference;
    return module.forward(std::move(inputs));
  } catch (const c10::Error& e) {
    throw Error(what + " failed: " + torch_message(e));
  } catch (const std::exception& e) {  // a `raise` in the script (torch::jit::JITException)
    throw Error(what + " failed: " + e.what());
  }
}

// The named parts of a module's output: a tuple (or list) whose elements come in the order of
// `names`, the last `optional` of them may be left out; or a dict with string keys among `names`.
// Missing parts are undefined IValues. Throws qnav::Error naming `what` and the contract.
inline std::vector<c10::IValue> unpack_output(const c10::IValue& out, const std::vector<std::string>& names,
                                              size_t optional, const std::string& what,
                                              const std::string& contract) {
  std::vector<c10::IValue> parts(names.size());
  const size_t required = names.size() - optional;
  auto fail = [&](const std::string& found) {
    throw Error(what + " returned " + found + "; the contract expects " + contract + " (docs/torchscript.md)");
  };
  if (out.isTuple() || out.isList()) {
    std::vector<c10::IValue> elements;
    if (out.isTuple())
      for (const auto& e : out.toTupleRef().elements()) elements.push_back(e);
    else
      for (const auto& e : out.toListRef()) elements.push_back(e);
    if (elements.size() < required || elements.size() > names.size()) fail("a " + describe(out));
    for (size_t i = 0; i < elements.size(); ++i) parts[i] = elements[i];
  } else if (out.isGenericDict()) {
    std::string keys;
    for (const auto& entry : out.toGenericDict()) {
      if (!entry.key().isString()) fail("a dict with a " + std::string(entry.key().tagKind()) + " key");
      const std::string key = entry.key().toStringRef();
      keys += (keys.empty() ? "'" : ", '") + key + "'";
      for (size_t i = 0; i < names.size(); ++i)
        if (names[i] == key) parts[i] = entry.value();
    }
    for (size_t i = 0; i < required; ++i)
      if (parts[i].isNone()) fail("a dict without '" + names[i] + "' (keys: " + (keys.empty() ? "none" : keys) + ")");
  } else {
    fail("a " + describe(out));
  }
  return parts;
}

}  // namespace qnav::torchscript
