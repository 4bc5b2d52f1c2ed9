; Streams of the Fetch tabletop domain, implemented in migu-tamp's `tabletop` module.
(define (stream fetch-tabletop)
  (:stream sample-grasp
    :inputs (?o)
    :domain (Graspable ?o)
    :outputs (?g)
    :certified (Grasp ?o ?g))
  (:stream sample-place
    :inputs (?o ?s)
    :domain (Stackable ?o ?s)
    :outputs (?p)
    :certified (and (Pose ?o ?p) (Supported ?o ?p ?s)))
  (:stream sample-stack
    :inputs (?o ?o2 ?p2)
    :domain (and (Support ?o ?o2) (Pose ?o2 ?p2))
    :outputs (?p)
    :certified (and (Pose ?o ?p) (SupportedBy ?o ?p ?o2 ?p2)))
  (:stream sample-near
    :inputs (?o ?r)
    :domain (and (Graspable ?o) (Point ?r))
    :outputs (?p)
    :certified (and (Pose ?o ?p) (NearPose ?o ?p ?r)))
  (:stream inverse-kinematics
    :inputs (?o ?p ?g)
    :domain (and (Pose ?o ?p) (Grasp ?o ?g))
    :outputs (?q ?t)
    :certified (and (Conf ?q) (Traj ?t) (Kin ?o ?p ?g ?q ?t) (GraspConf ?q ?o ?g)))
  (:stream plan-free-motion
    :inputs (?q1 ?q2)
    :domain (and (Conf ?q1) (Conf ?q2))
    :fluents (AtPose)
    :outputs (?t)
    :certified (and (Traj ?t) (FreeMotion ?q1 ?t ?q2)))
  (:stream plan-holding-motion
    :inputs (?q1 ?q2 ?o ?g)
    :domain (and (GraspConf ?q1 ?o ?g) (GraspConf ?q2 ?o ?g))
    :fluents (AtPose)
    :outputs (?t)
    :certified (and (Traj ?t) (HoldingMotion ?q1 ?t ?q2 ?o ?g)))
  (:stream test-cfree-pose-pose
    :inputs (?o ?p ?o2 ?p2)
    :domain (and (Pose ?o ?p) (Pose ?o2 ?p2))
    :certified (CFreePosePose ?o ?p ?o2 ?p2))
  (:stream test-cfree-traj-pose
    :inputs (?t ?o2 ?p2)
    :domain (and (Traj ?t) (Pose ?o2 ?p2))
    :certified (CFreeTrajPose ?t ?o2 ?p2))
)
