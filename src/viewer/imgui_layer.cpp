#include "viewer/imgui_layer.h"

#include <algorithm>

#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>
#include <imgui.h>

#include "viewer/presenter.h"

namespace voltex {
namespace {

void check_imgui_vk(VkResult r) {
    if (r < 0) vk_check(r, "ImGui Vulkan backend");
}

}  // namespace

ImGuiLayer::ImGuiLayer(VulkanContext& ctx, GLFWwindow* window, const Presenter& presenter) : ctx_(ctx) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    try {
        ImGuiIO& io = ImGui::GetIO();
        io.IniFilename = nullptr;  // no imgui.ini left in the user's working directory
        ImGui::StyleColorsDark();
        ImGui::GetStyle().WindowRounding = 4.0f;
        ImGui::GetStyle().Colors[ImGuiCol_WindowBg].w = 0.88f;

        glfw_ready_ = ImGui_ImplGlfw_InitForVulkan(window, true);
        if (!glfw_ready_) throw Error("view: ImGui's GLFW backend failed to start");

        // The backend needs one combined image sampler (its font); a few spare do no harm.
        VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 8};
        VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
        pi.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
        pi.maxSets = 8;
        pi.poolSizeCount = 1;
        pi.pPoolSizes = &size;
        VkDescriptorPool pool = VK_NULL_HANDLE;
        vk_check(vkCreateDescriptorPool(ctx.device(), &pi, nullptr, &pool), "vkCreateDescriptorPool");
        pool_ = UniqueDescriptorPool(ctx.device(), pool);

        ImGui_ImplVulkan_InitInfo info{};
        info.Instance = ctx.instance();
        info.PhysicalDevice = ctx.physical_device();
        info.Device = ctx.device();
        info.QueueFamily = ctx.queue_family();
        info.Queue = ctx.queue();
        info.DescriptorPool = pool_;
        info.Subpass = 0;
        info.MinImageCount = std::max(2u, presenter.min_image_count());
        info.ImageCount = std::max(info.MinImageCount, presenter.image_count());
        info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
        info.CheckVkResultFn = check_imgui_vk;
        vulkan_ready_ = ImGui_ImplVulkan_Init(&info, presenter.overlay_pass());
        if (!vulkan_ready_) throw Error("view: ImGui's Vulkan backend failed to start");
        ctx.submit_and_wait("the font upload", [](VkCommandBuffer cb) { ImGui_ImplVulkan_CreateFontsTexture(cb); });
        ImGui_ImplVulkan_DestroyFontUploadObjects();
    } catch (...) {
        shutdown();
        throw;
    }
}

ImGuiLayer::~ImGuiLayer() { shutdown(); }

void ImGuiLayer::shutdown() {
    vkDeviceWaitIdle(ctx_.device());
    if (vulkan_ready_) ImGui_ImplVulkan_Shutdown();
    if (glfw_ready_) ImGui_ImplGlfw_Shutdown();
    vulkan_ready_ = glfw_ready_ = false;
    if (ImGui::GetCurrentContext()) ImGui::DestroyContext();
    pool_.reset();
}

void ImGuiLayer::begin_frame() {
    ImGui_ImplVulkan_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
}

void ImGuiLayer::end_frame() { ImGui::Render(); }

void ImGuiLayer::draw(VkCommandBuffer cb) { ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cb); }

void ImGuiLayer::set_min_image_count(uint32_t n) { ImGui_ImplVulkan_SetMinImageCount(std::max(2u, n)); }

bool ImGuiLayer::wants_mouse() { return ImGui::GetCurrentContext() && ImGui::GetIO().WantCaptureMouse; }
bool ImGuiLayer::wants_keyboard() { return ImGui::GetCurrentContext() && ImGui::GetIO().WantCaptureKeyboard; }

}  // namespace voltex
