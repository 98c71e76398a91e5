! cel3d Fortran 2003 module: bind(C) interfaces to every function of cel3d.h, plus wrappers that
! trim and NUL-terminate strings and convert C strings to Fortran. Hand-written; a test checks
! that every function of the header has an interface here (tests/header.rs).
!
! Conventions: status codes are integer(c_int32_t), 0 = CEL_OK, < 0 error, > 0 warning. Units SI.
! Cell arrays are x fastest, i.e. a Fortran array dimensioned (nx, ny, nz). The handle is a
! type(c_ptr) (test it with c_associated); destroy it with cel_sim_destroy(sim).
module cel3d
  use, intrinsic :: iso_c_binding
  implicit none
  private :: c_to_f

  integer(c_int32_t), parameter :: CEL_OK = 0, CEL_ERR_NULL = -1, CEL_ERR_ARG = -2, &
       CEL_ERR_SIZE = -3, CEL_ERR_WRONG_STATE = -4, CEL_ERR_UNKNOWN = -5, CEL_ERR_IO = -6, &
       CEL_ERR_UNSTABLE = -7, CEL_ERR_POISONED = -8, CEL_ERR_PANIC = -9, CEL_ERR_NOT_BUILT = -10, &
       CEL_ERR_SCENE = -11, CEL_ERR_MEMORY = -12, CEL_ERR_CANCELLED = -13, CEL_ERR_MPI = -14, &
       CEL_WARN_END_TIME = 1
  ! Number of HJC parameters (cel_material_add_hjc, cel_hjc_preset_parameters).
  integer(c_int32_t), parameter :: CEL_HJC_PARAMETERS = 20
  ! Log levels (cel_set_log_callback).
  integer(c_int32_t), parameter :: CEL_LOG_OFF = 0, CEL_LOG_ERROR = 1, CEL_LOG_WARN = 2, &
       CEL_LOG_INFO = 3, CEL_LOG_DEBUG = 4, CEL_LOG_TRACE = 5

  type, bind(C) :: cel_config
     integer(c_int64_t) :: struct_size = 24
     integer(c_int64_t) :: threads = 0
     integer(c_int64_t) :: memory_limit_bytes = 0
  end type cel_config

  type, bind(C) :: cel_summary
     integer(c_int64_t) :: struct_size = 168
     real(c_double) :: time = 0
     integer(c_int64_t) :: cycle = 0
     real(c_double) :: mass = 0
     real(c_double) :: momentum(3) = 0
     real(c_double) :: internal_energy = 0
     real(c_double) :: kinetic_energy = 0
     real(c_double) :: total_energy = 0
     real(c_double) :: mass_error = 0
     real(c_double) :: energy_error = 0
     real(c_double) :: dt = 0
     real(c_double) :: mass_in = 0
     real(c_double) :: momentum_in(3) = 0
     real(c_double) :: energy_in = 0
     real(c_double) :: energy_absorbed = 0
     real(c_double) :: mass_balance_error = 0
     real(c_double) :: energy_balance_error = 0
  end type cel_summary

  ! Projectile readout (cel_projectile_get_state); status 0 flying, 1 stopped, 2 exited, 3 left.
  type, bind(C) :: cel_projectile_state
     integer(c_int64_t) :: struct_size = 192
     integer(c_int64_t) :: status = 0
     real(c_double) :: time = 0
     real(c_double) :: tip(3) = 0
     real(c_double) :: axis(3) = 0
     real(c_double) :: velocity(3) = 0
     real(c_double) :: angular_velocity(3) = 0
     real(c_double) :: force(3) = 0
     real(c_double) :: deceleration = 0
     real(c_double) :: deceleration_filtered = 0
     real(c_double) :: depth = 0
     real(c_double) :: depth_max = 0
     real(c_double) :: residual_velocity = 0
     real(c_double) :: end_time = 0
  end type cel_projectile_state

  ! The cell that sets the stable step (cel_sim_dt_limit); cell and axis are 0-based, -1 if none.
  type, bind(C) :: cel_dt_limit
     integer(c_int64_t) :: struct_size = 88
     integer(c_int64_t) :: cell(3) = -1
     integer(c_int64_t) :: axis = -1
     integer(c_int64_t) :: material = -1
     real(c_double) :: step = 0
     real(c_double) :: width = 0
     real(c_double) :: sound_speed = 0
     real(c_double) :: viscous_speed = 0
     real(c_double) :: flow_speed = 0
  end type cel_dt_limit

  ! Zero-copy view of a stored field (cel_field_view); use cel_field_view_f for a pointer array.
  type, bind(C) :: cel_view
     integer(c_int64_t) :: struct_size = 128
     type(c_ptr) :: data = c_null_ptr
     integer(c_int64_t) :: shape(3) = 0
     integer(c_int64_t) :: strides(3) = 0
     type(c_ptr) :: base = c_null_ptr
     integer(c_int64_t) :: padded(3) = 0
     integer(c_int64_t) :: offset(3) = 0
     integer(c_int32_t) :: location = 0
  end type cel_view

  interface
     function cel_version() bind(C, name="cel_version") result(v)
       import :: c_int32_t
       integer(c_int32_t) :: v
     end function
     function c_cel_version_string() bind(C, name="cel_version_string") result(p)
       import :: c_ptr
       type(c_ptr) :: p
     end function
     function cel_abi_version() bind(C, name="cel_abi_version") result(v)
       import :: c_int32_t
       integer(c_int32_t) :: v
     end function
     function c_cel_status_message(code) bind(C, name="cel_status_message") result(p)
       import :: c_ptr, c_int32_t
       integer(c_int32_t), value :: code
       type(c_ptr) :: p
     end function
     function c_cel_last_error() bind(C, name="cel_last_error") result(p)
       import :: c_ptr
       type(c_ptr) :: p
     end function
     function c_cel_has_feature(name) bind(C, name="cel_has_feature") result(r)
       import :: c_char, c_int32_t
       character(kind=c_char), dimension(*), intent(in) :: name
       integer(c_int32_t) :: r
     end function
     function c_cel_sim_create(config, sim) bind(C, name="cel_sim_create") result(st)
       import :: c_ptr, c_int32_t
       type(c_ptr), value :: config
       type(c_ptr), intent(out) :: sim
       integer(c_int32_t) :: st
     end function
     !> A handle decomposed over the ranks of a communicator, given as its Fortran handle
     !> (the INTEGER of `use mpi`, or comm%MPI_VAL of `use mpi_f08`); config may be c_null_ptr.
     function cel_sim_create_mpi(config, fortran_comm, sim) bind(C, name="cel_sim_create_mpi") result(st)
       import :: c_ptr, c_int32_t
       type(c_ptr), value :: config
       integer(c_int32_t), value :: fortran_comm
       type(c_ptr), intent(out) :: sim
       integer(c_int32_t) :: st
     end function
     !> Restart of a checkpoint on the ranks of a communicator, on any rank count (another count redistributes the boxes).
     function c_cel_sim_restart_mpi(path, config, fortran_comm, sim) bind(C, name="cel_sim_restart_mpi") result(st)
       import :: c_ptr, c_char, c_int32_t
       character(kind=c_char), dimension(*), intent(in) :: path
       type(c_ptr), value :: config
       integer(c_int32_t), value :: fortran_comm
       type(c_ptr), intent(out) :: sim
       integer(c_int32_t) :: st
     end function
     !> Boxes per axis of the decomposition (0, 0, 0 = automatic); before cel_sim_initialize.
     function cel_sim_set_decomposition(sim, px, py, pz) bind(C, name="cel_sim_set_decomposition") result(st)
       import :: c_ptr, c_int32_t
       type(c_ptr), value :: sim
       integer(c_int32_t), value :: px, py, pz
       integer(c_int32_t) :: st
     end function
     !> This rank's box: global offset(3) of its first cell (0-based) and cells(3), rank, ranks.
     function cel_sim_local_box(sim, offset, cells, rank, ranks) bind(C, name="cel_sim_local_box") result(st)
       import :: c_ptr, c_int32_t, c_int64_t
       type(c_ptr), value :: sim
       integer(c_int64_t), intent(out) :: offset(3), cells(3)
       integer(c_int32_t), intent(out) :: rank, ranks
       integer(c_int32_t) :: st
     end function
     subroutine c_cel_sim_destroy(sim) bind(C, name="cel_sim_destroy")
       import :: c_ptr
       type(c_ptr), intent(inout) :: sim
     end subroutine
     function c_cel_sim_last_error(sim) bind(C, name="cel_sim_last_error") result(p)
       import :: c_ptr
       type(c_ptr), value :: sim
       type(c_ptr) :: p
     end function
     function c_cel_sim_set_control(sim, name, value) bind(C, name="cel_sim_set_control") result(st)
       import :: c_ptr, c_char, c_double, c_int32_t
       type(c_ptr), value :: sim
       character(kind=c_char), dimension(*), intent(in) :: name
       real(c_double), value :: value
       integer(c_int32_t) :: st
     end function
     function cel_sim_initialize(sim) bind(C, name="cel_sim_initialize") result(st)
       import :: c_ptr, c_int32_t
       type(c_ptr), value :: sim
       integer(c_int32_t) :: st
     end function
     function cel_sim_step(sim, dt_taken) bind(C, name="cel_sim_step") result(st)
       import :: c_ptr, c_double, c_int32_t
       type(c_ptr), value :: sim
       real(c_double), intent(out) :: dt_taken
       integer(c_int32_t) :: st
     end function
     function cel_sim_advance_to(sim, t_end, progress, user) bind(C, name="cel_sim_advance_to") result(st)
       import :: c_ptr, c_double, c_int32_t, c_funptr
       type(c_ptr), value :: sim
       real(c_double), value :: t_end
       type(c_funptr), value :: progress
       type(c_ptr), value :: user
       integer(c_int32_t) :: st
     end function
     function cel_sim_time(sim, time) bind(C, name="cel_sim_time") result(st)
       import :: c_ptr, c_double, c_int32_t
       type(c_ptr), value :: sim
       real(c_double), intent(out) :: time
       integer(c_int32_t) :: st
     end function
     function cel_sim_cycle(sim, cycle) bind(C, name="cel_sim_cycle") result(st)
       import :: c_ptr, c_int64_t, c_int32_t
       type(c_ptr), value :: sim
       integer(c_int64_t), intent(out) :: cycle
       integer(c_int32_t) :: st
     end function
     function cel_sim_state(sim) bind(C, name="cel_sim_state") result(st)
       import :: c_ptr, c_int32_t
       type(c_ptr), value :: sim
       integer(c_int32_t) :: st
     end function
     function cel_grid_set_uniform(sim, axis, lo, hi, cells) bind(C, name="cel_grid_set_uniform") result(st)
       import :: c_ptr, c_double, c_int32_t, c_int64_t
       type(c_ptr), value :: sim
       integer(c_int32_t), value :: axis
       real(c_double), value :: lo, hi
       integer(c_int64_t), value :: cells
       integer(c_int32_t) :: st
     end function
     function cel_grid_set_nodes(sim, axis, nodes, count) bind(C, name="cel_grid_set_nodes") result(st)
       import :: c_ptr, c_double, c_int32_t, c_int64_t
       type(c_ptr), value :: sim
       integer(c_int32_t), value :: axis
       real(c_double), dimension(*), intent(in) :: nodes
       integer(c_int64_t), value :: count
       integer(c_int32_t) :: st
     end function
     function cel_grid_set_graded(sim, axis, segments, count) bind(C, name="cel_grid_set_graded") result(st)
       import :: c_ptr, c_double, c_int32_t, c_int64_t
       type(c_ptr), value :: sim
       integer(c_int32_t), value :: axis
       real(c_double), dimension(*), intent(in) :: segments
       integer(c_int64_t), value :: count
       integer(c_int32_t) :: st
     end function
     function c_cel_boundary_set(sim, axis, side, kind) bind(C, name="cel_boundary_set") result(st)
       import :: c_ptr, c_char, c_int32_t
       type(c_ptr), value :: sim
       integer(c_int32_t), value :: axis, side
       character(kind=c_char), dimension(*), intent(in) :: kind
       integer(c_int32_t) :: st
     end function
     function c_cel_material_add_ideal_gas(sim, name, gamma, id) bind(C, name="cel_material_add_ideal_gas") result(st)
       import :: c_ptr, c_char, c_double, c_int32_t
       type(c_ptr), value :: sim
       character(kind=c_char), dimension(*), intent(in) :: name
       real(c_double), value :: gamma
       integer(c_int32_t), intent(out) :: id
       integer(c_int32_t) :: st
     end function
     function c_cel_material_add_void(sim, name, id) bind(C, name="cel_material_add_void") result(st)
       import :: c_ptr, c_char, c_int32_t
       type(c_ptr), value :: sim
       character(kind=c_char), dimension(*), intent(in) :: name
       integer(c_int32_t), intent(out) :: id
       integer(c_int32_t) :: st
     end function
     function c_cel_material_add_mie_gruneisen(sim, name, rho0, c0, gamma0, a, s1, s2, s3, id) &
          bind(C, name="cel_material_add_mie_gruneisen") result(st)
       import :: c_ptr, c_char, c_double, c_int32_t
       type(c_ptr), value :: sim
       character(kind=c_char), dimension(*), intent(in) :: name
       real(c_double), value :: rho0, c0, gamma0, a, s1, s2, s3
       integer(c_int32_t), intent(out) :: id
       integer(c_int32_t) :: st
     end function
     function c_cel_material_add_hjc(sim, name, params, count, id) bind(C, name="cel_material_add_hjc") result(st)
       import :: c_ptr, c_char, c_double, c_int32_t
       type(c_ptr), value :: sim
       character(kind=c_char), dimension(*), intent(in) :: name
       real(c_double), dimension(*), intent(in) :: params
       integer(c_int32_t), value :: count
       integer(c_int32_t), intent(out) :: id
       integer(c_int32_t) :: st
     end function
     function c_cel_hjc_preset_parameters(preset, params, count) bind(C, name="cel_hjc_preset_parameters") result(st)
       import :: c_char, c_double, c_int32_t
       character(kind=c_char), dimension(*), intent(in) :: preset
       real(c_double), dimension(*), intent(out) :: params
       integer(c_int32_t), value :: count
       integer(c_int32_t) :: st
     end function
     function c_cel_projectile_set(sim, nose, crh, diameter, length, mass, tip, axis, velocity) &
          bind(C, name="cel_projectile_set") result(st)
       import :: c_ptr, c_char, c_double, c_int32_t
       type(c_ptr), value :: sim
       character(kind=c_char), dimension(*), intent(in) :: nose
       real(c_double), value :: crh, diameter, length, mass
       real(c_double), intent(in) :: tip(3), axis(3), velocity(3)
       integer(c_int32_t) :: st
     end function
     function cel_projectile_set_angular_velocity(sim, omega) bind(C, name="cel_projectile_set_angular_velocity") &
          result(st)
       import :: c_ptr, c_double, c_int32_t
       type(c_ptr), value :: sim
       real(c_double), intent(in) :: omega(3)
       integer(c_int32_t) :: st
     end function
     function cel_projectile_set_inertia(sim, axial, transverse) bind(C, name="cel_projectile_set_inertia") result(st)
       import :: c_ptr, c_double, c_int32_t
       type(c_ptr), value :: sim
       real(c_double), value :: axial, transverse
       integer(c_int32_t) :: st
     end function
     function cel_projectile_set_friction(sim, mu) bind(C, name="cel_projectile_set_friction") result(st)
       import :: c_ptr, c_double, c_int32_t
       type(c_ptr), value :: sim
       real(c_double), value :: mu
       integer(c_int32_t) :: st
     end function
     function cel_projectile_get_state(sim, out) bind(C, name="cel_projectile_get_state") result(st)
       import :: c_ptr, c_int32_t, cel_projectile_state
       type(c_ptr), value :: sim
       type(cel_projectile_state), intent(inout) :: out
       integer(c_int32_t) :: st
     end function
     function c_cel_material_add_preset(sim, preset, name, id) bind(C, name="cel_material_add_preset") result(st)
       import :: c_ptr, c_char, c_int32_t
       type(c_ptr), value :: sim
       character(kind=c_char), dimension(*), intent(in) :: preset, name
       integer(c_int32_t), intent(out) :: id
       integer(c_int32_t) :: st
     end function
     function cel_material_set_elastic_plastic(sim, material, shear_modulus, yield_stress) &
          bind(C, name="cel_material_set_elastic_plastic") result(st)
       import :: c_ptr, c_double, c_int32_t
       type(c_ptr), value :: sim
       integer(c_int32_t), value :: material
       real(c_double), value :: shear_modulus, yield_stress
       integer(c_int32_t) :: st
     end function
     function cel_material_set_johnson_cook(sim, material, shear_modulus, a, b, n, c, m, reference_rate, &
          room_temperature, melt_temperature, specific_heat) bind(C, name="cel_material_set_johnson_cook") result(st)
       import :: c_ptr, c_double, c_int32_t
       type(c_ptr), value :: sim
       integer(c_int32_t), value :: material
       real(c_double), value :: shear_modulus, a, b, n, c, m, reference_rate, room_temperature, &
            melt_temperature, specific_heat
       integer(c_int32_t) :: st
     end function
     function cel_material_set_priority(sim, material, priority) bind(C, name="cel_material_set_priority") result(st)
       import :: c_ptr, c_int32_t
       type(c_ptr), value :: sim
       integer(c_int32_t), value :: material, priority
       integer(c_int32_t) :: st
     end function
     function cel_region_fill_all(sim, material, density, sie, velocity) bind(C, name="cel_region_fill_all") result(st)
       import :: c_ptr, c_double, c_int32_t
       type(c_ptr), value :: sim
       integer(c_int32_t), value :: material
       real(c_double), value :: density, sie
       real(c_double), dimension(3), intent(in) :: velocity
       integer(c_int32_t) :: st
     end function
     function cel_region_fill_box(sim, material, lo, hi, density, sie, velocity) bind(C, name="cel_region_fill_box") result(st)
       import :: c_ptr, c_double, c_int32_t
       type(c_ptr), value :: sim
       integer(c_int32_t), value :: material
       real(c_double), dimension(3), intent(in) :: lo, hi
       real(c_double), value :: density, sie
       real(c_double), dimension(3), intent(in) :: velocity
       integer(c_int32_t) :: st
     end function
     function cel_region_fill_sphere(sim, material, centre, radius, density, sie, velocity) &
          bind(C, name="cel_region_fill_sphere") result(st)
       import :: c_ptr, c_double, c_int32_t
       type(c_ptr), value :: sim
       integer(c_int32_t), value :: material
       real(c_double), dimension(3), intent(in) :: centre
       real(c_double), value :: radius, density, sie
       real(c_double), dimension(3), intent(in) :: velocity
       integer(c_int32_t) :: st
     end function
     function cel_region_fill_cylinder(sim, material, base, axis, radius, density, sie, velocity) &
          bind(C, name="cel_region_fill_cylinder") result(st)
       import :: c_ptr, c_double, c_int32_t
       type(c_ptr), value :: sim
       integer(c_int32_t), value :: material
       real(c_double), dimension(3), intent(in) :: base, axis
       real(c_double), value :: radius, density, sie
       real(c_double), dimension(3), intent(in) :: velocity
       integer(c_int32_t) :: st
     end function
     function cel_region_fill_fractions(sim, material, fractions, len, density, sie, velocity) &
          bind(C, name="cel_region_fill_fractions") result(st)
       import :: c_ptr, c_double, c_int32_t, c_int64_t
       type(c_ptr), value :: sim
       integer(c_int32_t), value :: material
       real(c_double), dimension(*), intent(in) :: fractions
       integer(c_int64_t), value :: len
       real(c_double), value :: density, sie
       real(c_double), dimension(3), intent(in) :: velocity
       integer(c_int32_t) :: st
     end function
     function cel_region_deposit_energy(sim, centre, radius, energy) bind(C, name="cel_region_deposit_energy") result(st)
       import :: c_ptr, c_double, c_int32_t
       type(c_ptr), value :: sim
       real(c_double), dimension(3), intent(in) :: centre
       real(c_double), value :: radius, energy
       integer(c_int32_t) :: st
     end function
     function cel_velocity_set_radial(sim, centre, speed) bind(C, name="cel_velocity_set_radial") result(st)
       import :: c_ptr, c_double, c_int32_t
       type(c_ptr), value :: sim
       real(c_double), dimension(3), intent(in) :: centre
       real(c_double), value :: speed
       integer(c_int32_t) :: st
     end function
     function c_cel_field_shape(sim, name, shape) bind(C, name="cel_field_shape") result(st)
       import :: c_ptr, c_char, c_int64_t, c_int32_t
       type(c_ptr), value :: sim
       character(kind=c_char), dimension(*), intent(in) :: name
       integer(c_int64_t), dimension(3), intent(out) :: shape
       integer(c_int32_t) :: st
     end function
     function c_cel_field_read(sim, name, buffer, len) bind(C, name="cel_field_read") result(st)
       import :: c_ptr, c_char, c_double, c_int64_t, c_int32_t
       type(c_ptr), value :: sim
       character(kind=c_char), dimension(*), intent(in) :: name
       real(c_double), dimension(*), intent(out) :: buffer
       integer(c_int64_t), value :: len
       integer(c_int32_t) :: st
     end function
     ! Log records to a bind(C) subroutine cb(level, message, user) with
     ! integer(c_int32_t), value :: level; type(c_ptr), value :: message, user (message: C string).
     function cel_set_log_callback(cb, user, level) bind(C, name="cel_set_log_callback") result(st)
       import :: c_funptr, c_ptr, c_int32_t
       type(c_funptr), value :: cb
       type(c_ptr), value :: user
       integer(c_int32_t), value :: level
       integer(c_int32_t) :: st
     end function
     function c_cel_region_fill_stl(sim, material, path, scale, density, sie, velocity) &
          bind(C, name="cel_region_fill_stl") result(st)
       import :: c_ptr, c_char, c_double, c_int32_t
       type(c_ptr), value :: sim
       integer(c_int32_t), value :: material
       character(kind=c_char), dimension(*), intent(in) :: path
       real(c_double), value :: scale, density, sie
       real(c_double), dimension(3), intent(in) :: velocity
       integer(c_int32_t) :: st
     end function
     ! inside: a bind(C) function f(x, user) result(v) with real(c_double), intent(in) :: x(3);
     ! type(c_ptr), value :: user; real(c_double) :: v (<= 0 inside), passed as c_funloc(f).
     function cel_region_fill_function(sim, material, inside, user, density, sie, velocity) &
          bind(C, name="cel_region_fill_function") result(st)
       import :: c_ptr, c_funptr, c_double, c_int32_t
       type(c_ptr), value :: sim
       integer(c_int32_t), value :: material
       type(c_funptr), value :: inside
       type(c_ptr), value :: user
       real(c_double), value :: density, sie
       real(c_double), dimension(3), intent(in) :: velocity
       integer(c_int32_t) :: st
     end function
     function c_cel_field_view(sim, name, view) bind(C, name="cel_field_view") result(st)
       import :: c_ptr, c_char, c_int32_t, cel_view
       type(c_ptr), value :: sim
       character(kind=c_char), dimension(*), intent(in) :: name
       type(cel_view), intent(inout) :: view
       integer(c_int32_t) :: st
     end function
     function cel_sim_step_max(sim, dt_max, dt_taken) bind(C, name="cel_sim_step_max") result(st)
       import :: c_ptr, c_double, c_int32_t
       type(c_ptr), value :: sim
       real(c_double), value :: dt_max
       real(c_double), intent(out) :: dt_taken
       integer(c_int32_t) :: st
     end function
     function cel_sim_stable_dt(sim, dt) bind(C, name="cel_sim_stable_dt") result(st)
       import :: c_ptr, c_double, c_int32_t
       type(c_ptr), value :: sim
       real(c_double), intent(out) :: dt
       integer(c_int32_t) :: st
     end function
     function cel_sim_dt_limit(sim, out) bind(C, name="cel_sim_dt_limit") result(st)
       import :: c_ptr, c_int32_t, cel_dt_limit
       type(c_ptr), value :: sim
       type(cel_dt_limit), intent(inout) :: out
       integer(c_int32_t) :: st
     end function
     function cel_sim_summary(sim, out) bind(C, name="cel_sim_summary") result(st)
       import :: c_ptr, c_int32_t, cel_summary
       type(c_ptr), value :: sim
       type(cel_summary), intent(inout) :: out
       integer(c_int32_t) :: st
     end function
     function c_cel_sim_checkpoint(sim, path) bind(C, name="cel_sim_checkpoint") result(st)
       import :: c_ptr, c_char, c_int32_t
       type(c_ptr), value :: sim
       character(kind=c_char), dimension(*), intent(in) :: path
       integer(c_int32_t) :: st
     end function
     function c_cel_sim_restart(path, config, sim) bind(C, name="cel_sim_restart") result(st)
       import :: c_ptr, c_char, c_int32_t
       character(kind=c_char), dimension(*), intent(in) :: path
       type(c_ptr), value :: config
       type(c_ptr), intent(out) :: sim
       integer(c_int32_t) :: st
     end function
     function c_cel_output_write(sim, dir) bind(C, name="cel_output_write") result(st)
       import :: c_ptr, c_char, c_int32_t
       type(c_ptr), value :: sim
       character(kind=c_char), dimension(*), intent(in) :: dir
       integer(c_int32_t) :: st
     end function
     function cel_verify_riemann_density(gamma, left, right, x0, t, lo, hi, n, density) &
          bind(C, name="cel_verify_riemann_density") result(st)
       import :: c_double, c_int64_t, c_int32_t
       real(c_double), value :: gamma
       real(c_double), dimension(3), intent(in) :: left, right
       real(c_double), value :: x0, t, lo, hi
       integer(c_int64_t), value :: n
       real(c_double), dimension(*), intent(out) :: density
       integer(c_int32_t) :: st
     end function
     ! Reinforcing bars (rebar particles), SI units; see cel3d.h.
     function cel_rebar_add_bar(sim, material, start, end, diameter, bar_id) bind(C, name="cel_rebar_add_bar") &
          result(st)
       import :: c_ptr, c_double, c_int32_t
       type(c_ptr), value :: sim
       integer(c_int32_t), value :: material, bar_id
       real(c_double), intent(in) :: start(3), end(3)
       real(c_double), value :: diameter
       integer(c_int32_t) :: st
     end function
     function cel_rebar_add_bars(sim, material, count, starts, ends, diameters, ids) &
          bind(C, name="cel_rebar_add_bars") result(st)
       import :: c_ptr, c_double, c_int32_t, c_int64_t
       type(c_ptr), value :: sim
       integer(c_int32_t), value :: material
       integer(c_int64_t), value :: count
       real(c_double), intent(in) :: starts(*), ends(*), diameters(*)
       integer(c_int32_t), intent(in) :: ids(*)
       integer(c_int32_t) :: st
     end function
     function cel_rebar_add_mat(sim, material, axis, face, inward, cover, spacing, offset, diameter, lo, hi, &
          first_id, count) bind(C, name="cel_rebar_add_mat") result(st)
       import :: c_ptr, c_double, c_int32_t
       type(c_ptr), value :: sim
       integer(c_int32_t), value :: material, axis, first_id
       real(c_double), value :: face, inward, cover, spacing, offset, diameter
       real(c_double), intent(in) :: lo(3), hi(3)
       integer(c_int32_t), intent(out) :: count
       integer(c_int32_t) :: st
     end function
     function cel_rebar_set_eta(sim, eta) bind(C, name="cel_rebar_set_eta") result(st)
       import :: c_ptr, c_int32_t
       type(c_ptr), value :: sim
       integer(c_int32_t), value :: eta
       integer(c_int32_t) :: st
     end function
     function cel_rebar_count(sim, count) bind(C, name="cel_rebar_count") result(st)
       import :: c_ptr, c_int32_t, c_int64_t
       type(c_ptr), value :: sim
       integer(c_int64_t), intent(out) :: count
       integer(c_int32_t) :: st
     end function
     function c_cel_rebar_read(sim, quantity, out, len) bind(C, name="cel_rebar_read") result(st)
       import :: c_ptr, c_char, c_double, c_int32_t, c_int64_t
       type(c_ptr), value :: sim
       character(kind=c_char), dimension(*), intent(in) :: quantity
       real(c_double), dimension(*), intent(out) :: out
       integer(c_int64_t), value :: len
       integer(c_int32_t) :: st
     end function
     function c_strlen(s) bind(C, name="strlen") result(n)
       import :: c_ptr, c_size_t
       type(c_ptr), value :: s
       integer(c_size_t) :: n
     end function
  end interface

contains

  ! C string -> Fortran string (copy).
  function c_to_f(p) result(s)
    type(c_ptr), intent(in) :: p
    character(len=:), allocatable :: s
    character(kind=c_char), pointer :: chars(:)
    integer :: i, n
    if (.not. c_associated(p)) then
       s = ''
       return
    end if
    n = int(c_strlen(p))
    call c_f_pointer(p, chars, [n])
    allocate(character(len=n) :: s)
    do i = 1, n
       s(i:i) = chars(i)
    end do
  end function

  function cel_version_string() result(s)
    character(len=:), allocatable :: s
    s = c_to_f(c_cel_version_string())
  end function

  function cel_status_message(code) result(s)
    integer(c_int32_t), intent(in) :: code
    character(len=:), allocatable :: s
    s = c_to_f(c_cel_status_message(code))
  end function

  function cel_last_error() result(s)
    character(len=:), allocatable :: s
    s = c_to_f(c_cel_last_error())
  end function

  function cel_sim_last_error(sim) result(s)
    type(c_ptr), intent(in) :: sim
    character(len=:), allocatable :: s
    s = c_to_f(c_cel_sim_last_error(sim))
  end function

  function cel_has_feature(name) result(r)
    character(len=*), intent(in) :: name
    integer(c_int32_t) :: r
    r = c_cel_has_feature(trim(name) // c_null_char)
  end function

  ! Creates a handle with `threads` threads (0 = CEL_NUM_THREADS or all cores).
  function cel_sim_create(sim, threads) result(st)
    type(c_ptr), intent(out) :: sim
    integer, intent(in), optional :: threads
    integer(c_int32_t) :: st
    type(cel_config), target :: cfg
    cfg%struct_size = 24
    if (present(threads)) cfg%threads = threads
    st = c_cel_sim_create(c_loc(cfg), sim)
  end function

  subroutine cel_sim_destroy(sim)
    type(c_ptr), intent(inout) :: sim
    call c_cel_sim_destroy(sim)
  end subroutine

  function cel_sim_set_control(sim, name, value) result(st)
    type(c_ptr), intent(in) :: sim
    character(len=*), intent(in) :: name
    real(c_double), intent(in) :: value
    integer(c_int32_t) :: st
    st = c_cel_sim_set_control(sim, trim(name) // c_null_char, value)
  end function

  function cel_boundary_set(sim, axis, side, kind) result(st)
    type(c_ptr), intent(in) :: sim
    integer(c_int32_t), intent(in) :: axis, side
    character(len=*), intent(in) :: kind
    integer(c_int32_t) :: st
    st = c_cel_boundary_set(sim, axis, side, trim(kind) // c_null_char)
  end function

  function cel_material_add_ideal_gas(sim, name, gamma, id) result(st)
    type(c_ptr), intent(in) :: sim
    character(len=*), intent(in) :: name
    real(c_double), intent(in) :: gamma
    integer(c_int32_t), intent(out) :: id
    integer(c_int32_t) :: st
    st = c_cel_material_add_ideal_gas(sim, trim(name) // c_null_char, gamma, id)
  end function

  function cel_material_add_void(sim, name, id) result(st)
    type(c_ptr), intent(in) :: sim
    character(len=*), intent(in) :: name
    integer(c_int32_t), intent(out) :: id
    integer(c_int32_t) :: st
    st = c_cel_material_add_void(sim, trim(name) // c_null_char, id)
  end function

  function cel_material_add_mie_gruneisen(sim, name, rho0, c0, gamma0, a, s1, s2, s3, id) result(st)
    type(c_ptr), intent(in) :: sim
    character(len=*), intent(in) :: name
    real(c_double), intent(in) :: rho0, c0, gamma0, a, s1, s2, s3
    integer(c_int32_t), intent(out) :: id
    integer(c_int32_t) :: st
    st = c_cel_material_add_mie_gruneisen(sim, trim(name) // c_null_char, rho0, c0, gamma0, a, s1, s2, s3, id)
  end function

  function cel_material_add_preset(sim, preset, name, id) result(st)
    type(c_ptr), intent(in) :: sim
    character(len=*), intent(in) :: preset, name
    integer(c_int32_t), intent(out) :: id
    integer(c_int32_t) :: st
    st = c_cel_material_add_preset(sim, trim(preset) // c_null_char, trim(name) // c_null_char, id)
  end function

  ! Rigid projectile: nose "ogive" | "hemisphere" | "flat", SI units (cel3d.h).
  function cel_projectile_set(sim, nose, crh, diameter, length, mass, tip, axis, velocity) result(st)
    type(c_ptr), intent(in) :: sim
    character(len=*), intent(in) :: nose
    real(c_double), intent(in) :: crh, diameter, length, mass, tip(3), axis(3), velocity(3)
    integer(c_int32_t) :: st
    st = c_cel_projectile_set(sim, trim(nose) // c_null_char, crh, diameter, length, mass, tip, axis, velocity)
  end function

  ! HJC concrete from params(CEL_HJC_PARAMETERS), in the order of cel3d.h (SI).
  function cel_material_add_hjc(sim, name, params, id) result(st)
    type(c_ptr), intent(in) :: sim
    character(len=*), intent(in) :: name
    real(c_double), intent(in) :: params(:)
    integer(c_int32_t), intent(out) :: id
    integer(c_int32_t) :: st
    st = c_cel_material_add_hjc(sim, trim(name) // c_null_char, params, int(size(params), c_int32_t), id)
  end function

  ! Parameters of an HJC preset ("hjc-23mpa", "hjc-48mpa") into params(CEL_HJC_PARAMETERS).
  function cel_hjc_preset_parameters(preset, params) result(st)
    character(len=*), intent(in) :: preset
    real(c_double), intent(out) :: params(:)
    integer(c_int32_t) :: st
    st = c_cel_hjc_preset_parameters(trim(preset) // c_null_char, params, int(size(params), c_int32_t))
  end function

  function cel_field_shape(sim, name, shape) result(st)
    type(c_ptr), intent(in) :: sim
    character(len=*), intent(in) :: name
    integer(c_int64_t), intent(out) :: shape(3)
    integer(c_int32_t) :: st
    st = c_cel_field_shape(sim, trim(name) // c_null_char, shape)
  end function

  ! Reads a cell field into buffer(nx, ny, nz) (or any contiguous array of nx*ny*nz values).
  function cel_field_read(sim, name, buffer) result(st)
    type(c_ptr), intent(in) :: sim
    character(len=*), intent(in) :: name
    real(c_double), intent(out), contiguous :: buffer(:, :, :)
    integer(c_int32_t) :: st
    st = c_cel_field_read(sim, trim(name) // c_null_char, buffer, int(size(buffer), c_int64_t))
  end function

  !> Zero-copy, read-only view of a stored field as a pointer over the interior: (nx, ny, nz)
  !> for cell fields, (nx+1, ny+1, nz+1) for the node velocities. Valid until the next step,
  !> restart or destroy; nullified on failure.
  function cel_field_view_f(sim, name, view) result(st)
    type(c_ptr), intent(in) :: sim
    character(len=*), intent(in) :: name
    real(c_double), pointer, intent(out) :: view(:, :, :)
    integer(c_int32_t) :: st
    type(cel_view) :: v
    real(c_double), pointer :: full(:, :, :)
    integer(c_int64_t) :: a(3), b(3)
    nullify(view)
    st = c_cel_field_view(sim, trim(name) // c_null_char, v)
    if (st /= CEL_OK) return
    call c_f_pointer(v%base, full, v%padded)
    a = v%offset + 1
    b = v%offset + v%shape
    view => full(a(1):b(1), a(2):b(2), a(3):b(3))
  end function

  !> Fills the closed surface of an STL file; scale = metres per file unit.
  function cel_region_fill_stl(sim, material, path, scale, density, sie, velocity) result(st)
    type(c_ptr), intent(in) :: sim
    integer(c_int32_t), intent(in) :: material
    character(len=*), intent(in) :: path
    real(c_double), intent(in) :: scale, density, sie, velocity(3)
    integer(c_int32_t) :: st
    st = c_cel_region_fill_stl(sim, material, trim(path) // c_null_char, scale, density, sie, velocity)
  end function

  function cel_output_write(sim, dir) result(st)
    type(c_ptr), intent(in) :: sim
    character(len=*), intent(in) :: dir
    integer(c_int32_t) :: st
    st = c_cel_output_write(sim, trim(dir) // c_null_char)
  end function

  !> Writes a checkpoint of a running handle (the complete state; see cel_sim_restart).
  function cel_sim_checkpoint(sim, path) result(st)
    type(c_ptr), intent(in) :: sim
    character(len=*), intent(in) :: path
    integer(c_int32_t) :: st
    st = c_cel_sim_checkpoint(sim, trim(path) // c_null_char)
  end function

  !> Restarts a multi-rank checkpoint on the ranks of `fortran_comm` (the INTEGER handle).
  function cel_sim_restart_mpi(path, fortran_comm, sim) result(st)
    character(len=*), intent(in) :: path
    integer(c_int32_t), intent(in) :: fortran_comm
    type(c_ptr), intent(out) :: sim
    integer(c_int32_t) :: st
    st = c_cel_sim_restart_mpi(trim(path) // c_null_char, c_null_ptr, fortran_comm, sim)
  end function

  !> Creates a running handle from a checkpoint; threads as for cel_sim_create.
  function cel_sim_restart(path, sim, threads) result(st)
    character(len=*), intent(in) :: path
    type(c_ptr), intent(out) :: sim
    integer, intent(in), optional :: threads
    integer(c_int32_t) :: st
    type(cel_config), target :: cfg
    cfg%struct_size = 24
    if (present(threads)) cfg%threads = threads
    st = c_cel_sim_restart(trim(path) // c_null_char, c_loc(cfg), sim)
  end function

  !> Copies one rebar particle quantity ("x", "velocity_z", "plastic_strain", ...) into out(:).
  function cel_rebar_read(sim, quantity, out) result(st)
    type(c_ptr), intent(in) :: sim
    character(len=*), intent(in) :: quantity
    real(c_double), intent(out) :: out(:)
    integer(c_int32_t) :: st
    st = c_cel_rebar_read(sim, trim(quantity) // c_null_char, out, int(size(out), c_int64_t))
  end function
end module cel3d
