# core/: one small library a concern; dependencies point toward geometry and base.
function(pcm_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
endfunction()

pcm_library(pcm_base SOURCES base/byte_size.cc base/job_context.cc base/prefault.cc
            base/process_tag.cc base/status.cc base/temp_output.cc)
pcm_library(pcm_geometry SOURCES geometry/point_batch.cc geometry/box.cc geometry/kd_tree.cc
            DEPS pcm_base Eigen3::Eigen nanoflann::nanoflann)
pcm_library(pcm_codec SOURCES codec/block_codec.cc codec/crc32c.cc codec/direct_points.cc codec/geometry_coder.cc
            codec/lattice_plane.cc
            codec/normal_coder.cc codec/pcmz_format.cc codec/pcmz_reader.cc codec/pcmz_stream.cc
            codec/range_coder.cc
            DEPS pcm_octree TBB::tbb)
pcm_library(pcm_io SOURCES io/file_reader.cc io/format_detect.cc io/io_errors.cc io/mesh_file.cc
            io/mesh_ply.cc io/off_format.cc io/ply_header.cc io/ply_reader.cc io/ply_records.cc
            io/ply_vertex_reader.cc io/ply_writer.cc io/output_file.cc io/pcmz_file.cc
            io/point_file.cc io/read_ahead.cc io/text_fields.cc io/text_readers.cc
            DEPS pcm_codec FastFloat::fast_float Threads::Threads)
pcm_library(pcm_octree SOURCES octree/node_key.cc octree/octree.cc octree/octree_build.cc
            DEPS pcm_geometry TBB::tbb)
pcm_library(pcm_tiles SOURCES tiles/outlier_fence.cc tiles/spill_file.cc tiles/tile_files.cc
            tiles/tile_flow.cc tiles/tile_passes.cc tiles/tile_plan.cc tiles/tile_set.cc
            tiles/tile_storage.cc
            DEPS pcm_octree TBB::tbb)
if(PCM_SANITIZE)
  # oneTBB 2021.8's flow graph casts a task after its destructor ran (_flow_graph_impl.h), which
  # UBSan's vptr check reports: the one file instantiating it goes without that check.
  set_source_files_properties(tiles/tile_flow.cc PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr)
endif()
pcm_library(pcm_sampling SOURCES sampling/surface_sampler.cc DEPS pcm_io)
pcm_library(pcm_features SOURCES features/pca.cc features/classify.cc features/plane_fit.cc
            DEPS pcm_octree)
pcm_library(pcm_simplify SOURCES simplify/budget.cc simplify/flat_grid.cc simplify/leaf_selection.cc
            simplify/grid_cells.cc simplify/orientation.cc simplify/tile_analysis.cc
            simplify/tile_budget.cc simplify/tile_halo.cc
            simplify/tile_keeper.cc
            simplify/simplify.cc
            DEPS pcm_features pcm_tiles TBB::tbb)
pcm_library(pcm_refine SOURCES refine/fan.cc refine/local_surface.cc refine/loop_rules.cc
            refine/refine.cc refine/refine_round.cc refine/tiled_refine.cc
            DEPS pcm_tiles TBB::tbb)
pcm_library(pcm_pipeline SOURCES pipeline/engine.cc pipeline/job_io.cc pipeline/refine_job.cc
            pipeline/simplify_job.cc pipeline/tile_adapters.cc
            DEPS pcm_simplify pcm_refine pcm_tiles pcm_io)
pcm_library(pcm_render SOURCES render/camera.cc render/font.cc render/image.cc render/png.cc
            render/render.cc render/shading.cc render/splat.cc
            DEPS pcm_geometry PNG::PNG TBB::tbb)
pcm_library(pcm_compare SOURCES compare/cloud_distances.cc compare/mesh_distance.cc
            compare/compact_bias.cc compare/leaf_measures.cc compare/refined_compare.cc
            compare/compare.cc compare/parallel.cc
            DEPS pcm_simplify pcm_io TBB::tbb)
# Numbers for people (header only), and the compare report as text and JSON: shared by the CLI
# and the server, which answers Compare with both.
add_library(pcm_text INTERFACE)
target_include_directories(pcm_text INTERFACE ${PROJECT_SOURCE_DIR})
pcm_library(pcm_compare_summary SOURCES compare/compare_summary.cc
            DEPS pcm_compare pcm_text nlohmann_json::nlohmann_json fmt::fmt)
