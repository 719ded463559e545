pcm_test(io_test
         SOURCES mesh_file_test.cc ply_reader_errors_test.cc ply_reader_test.cc ply_writer_test.cc
                 point_file_test.cc georeferenced_test.cc read_ahead_test.cc
                 text_readers_test.cc pcmz_file_test.cc
         DEPS pcm_io)
