// The desktop window: GLFW set up for Vulkan (GLFW_NO_API, no OpenGL context) and the
// window's VkSurfaceKHR. Each owner releases what it made when it goes out of scope.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

struct GLFWwindow;

namespace voltex {

// glfwInit for the life of the object; GLFW errors become voltex::Error.
class GlfwLibrary {
public:
    GlfwLibrary();
    ~GlfwLibrary();
    GlfwLibrary(const GlfwLibrary&) = delete;
    GlfwLibrary& operator=(const GlfwLibrary&) = delete;

    // The instance extensions a surface on this window system needs
    // (glfwGetRequiredInstanceExtensions), for ContextOptions::instance_extensions.
    std::vector<std::string> required_instance_extensions() const;
};

class Window {
public:
    Window(uint32_t width, uint32_t height, const std::string& title);
    ~Window();
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;

    GLFWwindow* get() const { return window_; }
    // Pixels of the drawable area; 0x0 while the window is minimised.
    VkExtent2D framebuffer_size() const;

private:
    GLFWwindow* window_ = nullptr;
};

// A surface belongs to the instance, not the device, so DeviceHandle does not fit it.
class Surface {
public:
    Surface(VkInstance instance, GLFWwindow* window);
    ~Surface();
    Surface(const Surface&) = delete;
    Surface& operator=(const Surface&) = delete;

    VkSurfaceKHR get() const { return surface_; }

private:
    VkInstance instance_ = VK_NULL_HANDLE;
    VkSurfaceKHR surface_ = VK_NULL_HANDLE;
};

}  // namespace voltex
