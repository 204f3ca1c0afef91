// Dear ImGui (Debian's libimgui-dev) with its GLFW and Vulkan backends, drawing into the
// presenter's overlay pass. One per process: ImGui's backends keep global state.
#pragma once
#include <vulkan/vulkan.h>

#include "gpu/vulkan_context.h"

struct GLFWwindow;

namespace voltex {

class Presenter;

class ImGuiLayer {
public:
    // Install the app's own GLFW callbacks first: ImGui's backend chains to them.
    ImGuiLayer(VulkanContext& ctx, GLFWwindow* window, const Presenter& presenter);
    ~ImGuiLayer();
    ImGuiLayer(const ImGuiLayer&) = delete;
    ImGuiLayer& operator=(const ImGuiLayer&) = delete;

    void begin_frame();                // then build windows with ImGui:: calls
    void end_frame();                  // ImGui::Render(): the draw data for draw()
    void draw(VkCommandBuffer cb);     // inside the overlay pass
    void set_min_image_count(uint32_t n);

    // Whether ImGui used the last mouse or keyboard event (the app then leaves it alone).
    static bool wants_mouse();
    static bool wants_keyboard();

private:
    VulkanContext& ctx_;
    UniqueDescriptorPool pool_;
    bool glfw_ready_ = false, vulkan_ready_ = false;
    void shutdown();
};

}  // namespace voltex
