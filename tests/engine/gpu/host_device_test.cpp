// Host-owned device mode: the test plays the host. It creates the instance, device, queue, images
// and command buffer, hands them to the Engine, submits what record() wrote, and reads back. The
// image must equal the one the engine renders on its own device.
#include <cstring>

#include <gtest/gtest.h>
#include <volk.h>

#include "device_test.h"
#include "test_avatars.h"

namespace persona::test {
namespace {

#define HOST_CHECK(call) ASSERT_EQ((call), VK_SUCCESS) << #call

class HostDeviceTest : public DeviceTest {
 protected:
  void TearDown() override {
    if (device) vkDeviceWaitIdle(device);
    host_engine.reset();
    if (device) {
      for (VkImageView v : views) vkDestroyImageView(device, v, nullptr);
      for (VkImage i : images) vkDestroyImage(device, i, nullptr);
      if (buffer) vkDestroyBuffer(device, buffer, nullptr);
      for (VkDeviceMemory m : memories) vkFreeMemory(device, m, nullptr);
      if (pool) vkDestroyCommandPool(device, pool, nullptr);
      if (fence) vkDestroyFence(device, fence, nullptr);
      vkDestroyDevice(device, nullptr);
    }
    if (instance) vkDestroyInstance(instance, nullptr);
    DeviceTest::TearDown();
  }

  void create_host() {
    ASSERT_EQ(volkInitialize(), VK_SUCCESS);
    VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO, nullptr, "host", 0, "host", 0, VK_API_VERSION_1_3};
    VkInstanceCreateInfo ici{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO, nullptr, 0, &app, 0, nullptr, 0, nullptr};
    HOST_CHECK(vkCreateInstance(&ici, nullptr, &instance));
    volkLoadInstanceOnly(instance);
    std::uint32_t n = 1;
    VkResult r = vkEnumeratePhysicalDevices(instance, &n, &physical);
    ASSERT_TRUE(r == VK_SUCCESS || r == VK_INCOMPLETE);
    ASSERT_EQ(n, 1u);
    float prio = 1.0f;
    VkDeviceQueueCreateInfo q{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO, nullptr, 0, 0, 1, &prio};
    VkPhysicalDeviceVulkan13Features f13{};
    f13.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_3_FEATURES;
    f13.dynamicRendering = VK_TRUE;
    VkDeviceCreateInfo dci{};
    dci.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
    dci.pNext = &f13;
    dci.queueCreateInfoCount = 1;
    dci.pQueueCreateInfos = &q;
    HOST_CHECK(vkCreateDevice(physical, &dci, nullptr, &device));
    volkLoadDevice(device);
    vkGetDeviceQueue(device, 0, 0, &queue);
    vkGetPhysicalDeviceMemoryProperties(physical, &memory_props);
  }

  VkDeviceMemory allocate(const VkMemoryRequirements& req, VkMemoryPropertyFlags want) {
    for (std::uint32_t i = 0; i < memory_props.memoryTypeCount; ++i) {
      if ((req.memoryTypeBits & (1u << i)) && (memory_props.memoryTypes[i].propertyFlags & want) == want) {
        VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO, nullptr, req.size, i};
        VkDeviceMemory m = VK_NULL_HANDLE;
        EXPECT_EQ(vkAllocateMemory(device, &ai, nullptr, &m), VK_SUCCESS);
        memories.push_back(m);
        return m;
      }
    }
    ADD_FAILURE() << "no memory type";
    return VK_NULL_HANDLE;
  }

  VkImageView make_image(VkFormat format, VkImageUsageFlags usage, VkImageAspectFlags aspect, VkImage* out) {
    VkImageCreateInfo ii{};
    ii.sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO;
    ii.imageType = VK_IMAGE_TYPE_2D;
    ii.format = format;
    ii.extent = {kSize, kSize, 1};
    ii.mipLevels = 1;
    ii.arrayLayers = 1;
    ii.samples = VK_SAMPLE_COUNT_1_BIT;
    ii.tiling = VK_IMAGE_TILING_OPTIMAL;
    ii.usage = usage;
    VkImage image = VK_NULL_HANDLE;
    EXPECT_EQ(vkCreateImage(device, &ii, nullptr, &image), VK_SUCCESS);
    images.push_back(image);
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(device, image, &req);
    vkBindImageMemory(device, image, allocate(req, 0), 0);
    VkImageViewCreateInfo vi{};
    vi.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO;
    vi.image = image;
    vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vi.format = format;
    vi.subresourceRange = {aspect, 0, 1, 0, 1};
    VkImageView view = VK_NULL_HANDLE;
    EXPECT_EQ(vkCreateImageView(device, &vi, nullptr, &view), VK_SUCCESS);
    views.push_back(view);
    *out = image;
    return view;
  }

  static void barrier(VkCommandBuffer cmd, VkImage image, VkImageAspectFlags aspect, VkImageLayout from,
                      VkImageLayout to, VkPipelineStageFlags src, VkAccessFlags src_access, VkPipelineStageFlags dst,
                      VkAccessFlags dst_access) {
    VkImageMemoryBarrier b{};
    b.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER;
    b.srcAccessMask = src_access;
    b.dstAccessMask = dst_access;
    b.oldLayout = from;
    b.newLayout = to;
    b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {aspect, 0, 1, 0, 1};
    vkCmdPipelineBarrier(cmd, src, dst, 0, 0, nullptr, 0, nullptr, 1, &b);
  }

  static constexpr std::uint32_t kSize = 128;
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  VkPhysicalDeviceMemoryProperties memory_props{};
  std::vector<VkImage> images;
  std::vector<VkImageView> views;
  std::vector<VkDeviceMemory> memories;
  VkBuffer buffer = VK_NULL_HANDLE;
  VkCommandPool pool = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
  std::unique_ptr<Engine> host_engine;
};

TEST_F(HostDeviceTest, RecordsIntoTheHostsCommandBufferAndMatchesOwnDevice) {
  // Reference: the fixture's own-device engine.
  auto asset = std::make_shared<AvatarAsset>(make_test_avatar({9, true, true}));
  auto ref_id = engine->add_avatar(asset);
  ASSERT_TRUE(ref_id.ok()) << ref_id.error().describe();
  engine->pose(*ref_id)->weights[0] = {0.5f, 0.3f, 1.0f};
  RenderView view;
  view.width = view.height = kSize;
  view.yaw_deg = 15.0f;
  auto reference = engine->render_offscreen(*ref_id, view);
  ASSERT_TRUE(reference.ok()) << reference.error().describe();
  Camera camera{reference->view, reference->projection};

  ASSERT_NO_FATAL_FAILURE(create_host());
  EngineConfig config;
  config.host = HostDevice{instance, physical, device, 0, queue, vkGetInstanceProcAddr, vkGetDeviceProcAddr};
  auto e = Engine::create(config);
  ASSERT_TRUE(e.ok()) << e.error().describe();
  host_engine = std::move(*e);
  EXPECT_FALSE(host_engine->owns_device());
  auto id = host_engine->add_avatar(asset);
  ASSERT_TRUE(id.ok()) << id.error().describe();
  host_engine->pose(*id)->weights[0] = {0.5f, 0.3f, 1.0f};
  auto refused = host_engine->render_offscreen(*id, view);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, ErrorCode::unsupported);

  VkImage color = VK_NULL_HANDLE, depth = VK_NULL_HANDLE;
  RecordTarget target;
  target.color_view = make_image(VK_FORMAT_R8G8B8A8_SRGB, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                                 VK_IMAGE_ASPECT_COLOR_BIT, &color);
  target.depth_view = make_image(VK_FORMAT_D32_SFLOAT, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, VK_IMAGE_ASPECT_DEPTH_BIT, &depth);
  target.width = target.height = kSize;
  target.clear_color = view.clear_color;

  VkBufferCreateInfo bi{};
  bi.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  bi.size = kSize * kSize * 4;
  bi.usage = VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  HOST_CHECK(vkCreateBuffer(device, &bi, nullptr, &buffer));
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(device, buffer, &req);
  VkDeviceMemory mem = allocate(req, VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
  HOST_CHECK(vkBindBufferMemory(device, buffer, mem, 0));

  VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO, nullptr, 0, 0};
  HOST_CHECK(vkCreateCommandPool(device, &pi, nullptr, &pool));
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO, nullptr, pool,
                                 VK_COMMAND_BUFFER_LEVEL_PRIMARY, 1};
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  HOST_CHECK(vkAllocateCommandBuffers(device, &ai, &cmd));
  VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO, nullptr,
                                 VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT, nullptr};
  HOST_CHECK(vkBeginCommandBuffer(cmd, &begin));
  barrier(cmd, color, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
          VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
          VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
  barrier(cmd, depth, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL,
          VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, 0, VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT,
          VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT);
  // Two frames into one command buffer: the second must order itself after the first.
  auto r1 = host_engine->record(cmd, *id, target, camera);
  ASSERT_TRUE(r1.ok()) << r1.error().describe();
  auto r2 = host_engine->record(cmd, *id, target, camera);
  ASSERT_TRUE(r2.ok()) << r2.error().describe();
  barrier(cmd, color, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
          VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
          VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
  VkBufferImageCopy region{};
  region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  region.imageExtent = {kSize, kSize, 1};
  vkCmdCopyImageToBuffer(cmd, color, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buffer, 1, &region);
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER, nullptr, VK_ACCESS_TRANSFER_WRITE_BIT, VK_ACCESS_HOST_READ_BIT};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &mb, 0, nullptr, 0, nullptr);
  HOST_CHECK(vkEndCommandBuffer(cmd));
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO, nullptr, 0};
  HOST_CHECK(vkCreateFence(device, &fi, nullptr, &fence));
  VkSubmitInfo si{};
  si.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  HOST_CHECK(vkQueueSubmit(queue, 1, &si, fence));
  HOST_CHECK(vkWaitForFences(device, 1, &fence, VK_TRUE, UINT64_MAX));

  void* mapped = nullptr;
  HOST_CHECK(vkMapMemory(device, mem, 0, VK_WHOLE_SIZE, 0, &mapped));
  std::vector<std::uint8_t> pixels(kSize * kSize * 4);
  std::memcpy(pixels.data(), mapped, pixels.size());
  vkUnmapMemory(device, mem);
  std::size_t differing = 0;
  for (std::size_t i = 0; i < pixels.size(); ++i) differing += pixels[i] != reference->rgba8[i];
  EXPECT_EQ(differing, 0u) << "host-device render differs from the own-device render";
  EXPECT_NE(pixels[4 * (kSize / 2 * kSize + kSize / 2)], pixels[0]);  // the avatar is in the middle
}

}  // namespace
}  // namespace persona::test
