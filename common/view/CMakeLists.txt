# mmt::view — the live 3D view of both domains (scene_view.hpp). PCL's visualization module and VTK stay
# PRIVATE: the header speaks plain data. find_package(PCL COMPONENTS visualization) would configure VTK's
# exported targets, which need MPI for C (a language this project does not enable), so link the libraries.
find_package(PCL 1.13 REQUIRED COMPONENTS common)
find_library(PCL_VISUALIZATION_LIBRARY pcl_visualization REQUIRED)
find_path(MMT_VTK_INCLUDE_DIR vtkRenderWindow.h PATH_SUFFIXES vtk-9.1 REQUIRED)
set(MMT_VTK_LIBRARIES)
foreach(lib vtkRenderingCore vtkRenderingLOD vtkCommonCore vtkCommonExecutionModel vtkCommonDataModel
            vtkCommonMath vtkRenderingOpenGL2 vtkRenderingFreeType vtkRenderingAnnotation vtkInteractionStyle
            vtkFiltersSources vtkFiltersCore vtkFiltersGeneral vtkCommonTransforms vtkCommonMisc vtkIOImage)
  find_library(MMT_${lib}_LIBRARY ${lib}-9.1 REQUIRED)
  list(APPEND MMT_VTK_LIBRARIES ${MMT_${lib}_LIBRARY})
endforeach()

find_package(X11 REQUIRED)  # x_display.cpp: is DISPLAY answering, before VTK is asked
add_library(mmt_view STATIC scene_view.cpp x_display.cpp)
add_library(mmt::view ALIAS mmt_view)
target_include_directories(mmt_view SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${MMT_VTK_INCLUDE_DIR})
target_compile_definitions(mmt_view PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(mmt_view
  PUBLIC mmt::common
  PRIVATE mmt::warnings ${PCL_VISUALIZATION_LIBRARY} pcl_common ${MMT_VTK_LIBRARIES} X11::X11)
