#include "viewer/window.h"

#include <algorithm>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include "gpu/vk_handles.h"
#include "util/error.h"

namespace voltex {
namespace {

// GLFW reports errors through a callback; keep the last one so the throw can name it.
std::string g_last_glfw_error;

void on_glfw_error(int code, const char* text) {
    std::string t = text ? text : "unknown error";
    while (!t.empty() && t.back() == ' ') t.pop_back();
    g_last_glfw_error = t + " (" + std::to_string(code) + ")";
}

}  // namespace

GlfwLibrary::GlfwLibrary() {
    glfwSetErrorCallback(on_glfw_error);
    if (!glfwInit())
        throw Error("view: cannot open a window: " + g_last_glfw_error +
                    " (no display? run under xvfb-run for headless use)");
    if (!glfwVulkanSupported()) {
        glfwTerminate();
        throw Error("view: GLFW finds no Vulkan loader that can present to windows");
    }
}

GlfwLibrary::~GlfwLibrary() { glfwTerminate(); }

std::vector<std::string> GlfwLibrary::required_instance_extensions() const {
    uint32_t n = 0;
    const char** names = glfwGetRequiredInstanceExtensions(&n);
    if (!names) throw Error("view: this window system offers no Vulkan surface extension");
    return {names, names + n};
}

Window::Window(uint32_t width, uint32_t height, const std::string& title) {
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);  // Vulkan draws; no OpenGL context
    glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
    window_ = glfwCreateWindow(int(width), int(height), title.c_str(), nullptr, nullptr);
    if (!window_) throw Error("view: cannot create a " + std::to_string(width) + "x" +
                              std::to_string(height) + " window: " + g_last_glfw_error);
}

Window::~Window() { glfwDestroyWindow(window_); }

VkExtent2D Window::framebuffer_size() const {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_, &w, &h);
    return {uint32_t(std::max(w, 0)), uint32_t(std::max(h, 0))};
}

Surface::Surface(VkInstance instance, GLFWwindow* window) : instance_(instance) {
    vk_check(glfwCreateWindowSurface(instance, window, nullptr, &surface_), "glfwCreateWindowSurface");
}

Surface::~Surface() {
    if (surface_) vkDestroySurfaceKHR(instance_, surface_, nullptr);
}

}  // namespace voltex
