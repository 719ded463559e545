# Voluntary disruptions (node drains, upgrades) take one replica at a time; its running jobs get
# the drain timeout to finish.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: pcm
spec:
  maxUnavailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: pcm
