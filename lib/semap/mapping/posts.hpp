// The posts method (Sec. IV-B, IV-E, IV-F): a forwarding header for code that
// wants all of it. New code includes what it uses: beam.hpp (beam pixels and
// the voxel walk), post_map.hpp (PostMap: placement, merge, decay, storage)
// and posts_file.hpp (posts.csv and posts.pcd).
#pragma once

#include "semap/mapping/beam.hpp"
#include "semap/mapping/post_map.hpp"
#include "semap/mapping/posts_file.hpp"
